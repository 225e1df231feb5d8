#include "model/dbn/navigator.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "model/dancer_mask.h"

namespace troupe::dbn {
namespace nn = torch::nn;

// Query-frame chunks per attention call (see causal_attention); any value gives the same result.
constexpr int64_t kQueryChunks = 4;

torch::Tensor sinusoidal_encoding(int64_t count, int64_t dim, const torch::TensorOptions& options) {
  const auto position = torch::arange(count, options).unsqueeze(1);  // (count, 1)
  const auto channel = torch::arange(dim, options);                  // (dim,)
  const auto pair = torch::floor(channel / 2) * 2;                   // 2i for channels 2i, 2i+1
  const auto angle = position * torch::exp(pair * (-std::log(10000.0) / static_cast<double>(dim)));  // (count, dim)
  const auto even = (torch::remainder(channel, 2) == 0);
  return torch::where(even, torch::sin(angle), torch::cos(angle));
}

MusicEncoderImpl::MusicEncoderImpl(const DbnConfig& c) {
  mlp_ = register_module("mlp", nn::Sequential(nn::Linear(c.music_dim, c.music_hidden), nn::LeakyReLU(),
                                               nn::Linear(c.music_hidden, c.music_hidden), nn::LeakyReLU(),
                                               nn::Linear(c.music_hidden, c.hidden)));
}

torch::Tensor MusicEncoderImpl::forward(const torch::Tensor& music) { return mlp_->forward(music); }

TrajectoryAttentionImpl::TrajectoryAttentionImpl(const DbnConfig& c) : heads_(c.heads) {
  const auto h = c.hidden;
  norm_attention_ = register_module("norm_attention", nn::LayerNorm(nn::LayerNormOptions({h})));
  query_ = register_module("query", nn::Linear(h, h));
  key_ = register_module("key", nn::Linear(h, h));
  value_ = register_module("value", nn::Linear(h, h));
  out_ = register_module("out", nn::Linear(h, h));
  // B starts at zero: attention is initially uninformed by lag, and learns how far back to look.
  lag_bias_ = register_parameter("lag_bias", torch::zeros({c.heads, c.window}));
  norm_mlp_ = register_module("norm_mlp", nn::LayerNorm(nn::LayerNormOptions({h})));
  mlp_ = register_module("mlp",
                         nn::Sequential(nn::Linear(h, c.mlp_ratio * h), nn::GELU(), nn::Linear(c.mlp_ratio * h, h)));
  dropout_ = register_module("dropout", nn::Dropout(c.dropout));
}

torch::Tensor TrajectoryAttentionImpl::split_heads(const torch::Tensor& x, int64_t dancers) const {
  return x.reshape({x.size(0), dancers, x.size(1) / dancers, heads_, -1}).permute({0, 3, 1, 2, 4});
}

torch::Tensor TrajectoryAttentionImpl::causal_attention(const torch::Tensor& queries_in, const torch::Tensor& keys_in,
                                                        const torch::Tensor& lag, const torch::Tensor& key_bias) {
  const auto batch = queries_in.size(0), tokens = queries_in.size(1), frames = lag.size(0), dancers = tokens / frames;
  const auto head_dim = queries_in.size(-1) / heads_;
  // (B, heads, C, T, d). 1/sqrt(d) is applied to q, which is far smaller than the scores.
  const auto q = split_heads(query_(queries_in), dancers) * (1.0 / std::sqrt(static_cast<double>(head_dim)));
  const auto k = split_heads(key_(keys_in), dancers);
  const auto v = split_heads(value_(keys_in), dancers);
  // B + mask per (query frame, key frame): the bias at their lag, and -inf where the key's frame
  // is later than the query's (mask_ij of Eq. 3). Lag 0 is always allowed, so no row is fully
  // masked. (heads, T, T), broadcast over the dancers of both tokens rather than built (N, N).
  const auto bias = lag_bias_.index_select(1, lag.clamp_min(0).flatten())
                        .view({heads_, frames, frames})
                        .masked_fill(lag < 0, -std::numeric_limits<float>::infinity());
  // Padding dancers as keys: (B, C) -> (B, 1, 1, 1, C, 1) over the score layout below.
  const auto dancer_bias = key_bias.defined() ? key_bias.view({batch, 1, 1, 1, dancers, 1}) : torch::Tensor();
  // The scores are the cost (B x heads x N x N floats), and the mask zeroes half of them, so the
  // query frames go in chunks that each score only the key frames up to their last frame.
  const auto chunk = (frames + kQueryChunks - 1) / kQueryChunks;
  std::vector<torch::Tensor> outputs;
  for (int64_t first = 0; first < frames; first += chunk) {
    const auto count = std::min(chunk, frames - first), seen = first + count;
    const auto qc = q.narrow(3, first, count).reshape({batch, heads_, dancers * count, head_dim});
    const auto kc = k.narrow(3, 0, seen).reshape({batch, heads_, dancers * seen, head_dim});
    const auto vc = v.narrow(3, 0, seen).reshape({batch, heads_, dancers * seen, head_dim});
    // (B, heads, C, count, C, seen) + (1, heads, 1, count, 1, seen). Out of place: an in-place add
    // on this view would make autograd copy the whole score gradient.
    const auto chunk_bias = bias.narrow(1, first, count).narrow(2, 0, seen).unsqueeze(0).unsqueeze(2).unsqueeze(4);
    auto scores =
        torch::matmul(qc, kc.transpose(-2, -1)).view({batch, heads_, dancers, count, dancers, seen}) + chunk_bias;
    if (dancer_bias.defined()) scores = scores + dancer_bias;
    const auto weights = torch::softmax(scores.view({batch, heads_, dancers * count, dancers * seen}), -1);
    outputs.push_back(torch::matmul(weights, vc).view({batch, heads_, dancers, count, head_dim}));
  }
  const auto y = torch::cat(outputs, 3);  // (B, heads, C, T, d)
  return out_(y.permute({0, 2, 3, 1, 4}).reshape({batch, tokens, -1}));
}

torch::Tensor TrajectoryAttentionImpl::forward(const torch::Tensor& tokens, const torch::Tensor& music,
                                               const torch::Tensor& lag, const torch::Tensor& key_bias) {
  const auto normed = norm_attention_(tokens);
  auto h = tokens + dropout_(causal_attention(normed + music, normed, lag, key_bias));
  return h + dropout_(mlp_->forward(norm_mlp_(h)));
}

TrajectoryEncoderImpl::TrajectoryEncoderImpl(const DbnConfig& c) {
  lstm_ = register_module("lstm", nn::LSTM(nn::LSTMOptions(2, c.hidden).num_layers(c.lstm_layers).batch_first(true)));
  identity_ = register_module("identity", nn::Embedding(c.max_dancers, c.hidden));
  blocks_ = register_module("blocks", nn::ModuleList());
  for (int64_t m = 0; m < c.blocks; ++m) blocks_->push_back(TrajectoryAttention(c));
  norm_out_ = register_module("norm_out", nn::LayerNorm(nn::LayerNormOptions({c.hidden})));
}

torch::Tensor TrajectoryEncoderImpl::forward(const torch::Tensor& trajectories, const torch::Tensor& music,
                                             const torch::Tensor& present) {
  const auto batch = trajectories.size(0), dancers = trajectories.size(1), frames = trajectories.size(2);
  // P: each dancer's own path through time, (B*C, T, 2) -> (B*C, T, H); batch_first output is not contiguous.
  const auto paths = std::get<0>(lstm_->forward(trajectories.reshape({batch * dancers, frames, 2})));
  const auto hidden = paths.size(-1);
  const auto identity = identity_->weight.narrow(0, 0, dancers).view({1, dancers, 1, hidden});
  const auto temporal = sinusoidal_encoding(frames, hidden, paths.options()).view({1, 1, frames, hidden});
  // Tokens dancer-major: token d*T + t is dancer d at frame t.
  auto tokens = (paths.reshape({batch, dancers, frames, hidden}) + identity + temporal)
                    .reshape({batch, dancers * frames, hidden});
  const auto token_music =
      music.unsqueeze(1).expand({batch, dancers, frames, hidden}).reshape({batch, dancers * frames, hidden});
  const auto frame = torch::arange(frames, trajectories.options().dtype(torch::kLong));
  const auto lag = frame.unsqueeze(1) - frame.unsqueeze(0);  // (T, T): query frame - key frame
  const auto key_bias = model::absent_key_bias(present, tokens.options());
  for (const auto& block : *blocks_) {
    tokens = block->as<TrajectoryAttentionImpl>()->forward(tokens, token_music, lag, key_bias);
  }
  return norm_out_(tokens).reshape({batch, dancers, frames, hidden});
}

MlpDecoderImpl::MlpDecoderImpl(const DbnConfig& c) {
  const auto h = c.hidden;
  mlp_ =
      register_module("mlp", nn::Sequential(nn::Linear(2 * h, 2 * h), nn::LeakyReLU(), nn::Linear(2 * h, 2 * h),
                                            nn::LeakyReLU(), nn::Linear(2 * h, h), nn::LeakyReLU(), nn::Linear(h, 2)));
}

torch::Tensor MlpDecoderImpl::forward(const torch::Tensor& features) { return mlp_->forward(features); }

DanceBeatNavigatorImpl::DanceBeatNavigatorImpl(const DbnConfig& config) : config_(config) {
  config_.validate();
  music_encoder_ = register_module("music_encoder", MusicEncoder(config_));
  trajectory_encoder_ = register_module("trajectory_encoder", TrajectoryEncoder(config_));
  decoder_ = register_module("decoder", MlpDecoder(config_));
}

void DanceBeatNavigatorImpl::check_inputs(const torch::Tensor& trajectories, const torch::Tensor& music,
                                          const torch::Tensor& present) const {
  std::ostringstream problem;
  if (trajectories.dim() != 4 || trajectories.size(3) != 2) {
    problem << "trajectories must be (batch, dancers, frames, 2), got " << trajectories.sizes();
  } else if (trajectories.size(1) < 1 || trajectories.size(1) > config_.max_dancers) {
    problem << "this model takes 1.." << config_.max_dancers << " dancers, got " << trajectories.size(1);
  } else if (trajectories.size(2) < 1 || trajectories.size(2) > config_.window) {
    problem << "this model takes 1.." << config_.window << " frames per call, got " << trajectories.size(2);
  } else if (music.dim() != 3 || music.size(0) != trajectories.size(0) ||
             music.size(1) != trajectories.size(2) + config_.step || music.size(2) != config_.music_dim) {
    problem << "music must be (batch " << trajectories.size(0) << ", frames + step "
            << trajectories.size(2) + config_.step << ", music_dim " << config_.music_dim << "), got " << music.sizes();
  } else {
    model::check_present(present, trajectories.size(0), trajectories.size(1), "DBN input");
    return;
  }
  throw Error("DBN input: " + problem.str());
}

torch::Tensor DanceBeatNavigatorImpl::forward(const torch::Tensor& trajectories, const torch::Tensor& music,
                                              const torch::Tensor& present) {
  check_inputs(trajectories, music, present);
  const auto batch = trajectories.size(0), dancers = trajectories.size(1), frames = trajectories.size(2);
  const auto m = music_encoder_(music);                                             // (B, T + step, H)
  const auto features = trajectory_encoder_(trajectories, m.narrow(1, 0, frames), present);  // (B, C, T, H)
  // The music of the frame being predicted, t + step, for every dancer.
  const auto target_music = m.narrow(1, config_.step, frames).unsqueeze(1).expand({batch, dancers, frames, m.size(-1)});
  return decoder_(torch::cat({features, target_music}, -1));  // (B, C, T, 2)
}

}  // namespace troupe::dbn
