#include "model/dbn/navigator.h"

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "model/common/rows.h"
#include "model/common/ops.h"
#include "model/dancer_mask.h"
#include "model/dbn/causal_attention.h"
#include "model/dbn/temporal_lstm.h"

namespace troupe::dbn {
namespace nn = torch::nn;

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

torch::Tensor MusicEncoderImpl::forward(const torch::Tensor& music) { return model::apply_to_rows(mlp_, music); }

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
  dropout_ = register_module("dropout", model::Dropout(c.dropout));
}

torch::Tensor TrajectoryAttentionImpl::split_heads(const torch::Tensor& x) const {
  return x.view({x.size(0), x.size(1), heads_, -1}).transpose(1, 2);
}

KeyValueProjection TrajectoryAttentionImpl::key_value_projection() const {
  return {torch::cat({key_->weight, value_->weight}).t(), torch::cat({key_->bias, value_->bias})};
}

torch::Tensor TrajectoryAttentionImpl::causal_attention(const torch::Tensor& queries_in, const torch::Tensor& keys_in,
                                                        int64_t frames, const torch::Tensor& present) {
  const auto batch = queries_in.size(0), tokens = queries_in.size(1), hidden = queries_in.size(-1);
  // (B, heads, N, d). 1/sqrt(d) is applied to q, which is far smaller than the scores, inside
  // its product: scale * (x W^T + b).
  const double scale = 1.0 / std::sqrt(static_cast<double>(hidden / heads_));
  const auto q = split_heads(model::map_row_chunks(queries_in.reshape({-1, hidden}), [&](const torch::Tensor& rows) {
                               return torch::addmm(query_->bias, rows, query_->weight.t(), scale, scale);
                             }).view({batch, tokens, hidden}));
  // Keys and values in one product; k and v are views of its halves.
  const auto project = key_value_projection();
  const auto keys_values = model::map_row_chunks(keys_in.reshape({-1, hidden}), [&](const torch::Tensor& rows) {
                             return project(rows);
                           }).view({batch, -1, 2 * hidden});
  const auto k = split_heads(keys_values.narrow(-1, 0, hidden));
  const auto v = split_heads(keys_values.narrow(-1, hidden, hidden));
  const auto y = causal_trajectory_attention(q, k, v, lag_bias_, present, frames);  // (B, heads, N, d)
  return model::apply_to_rows(out_, y.transpose(1, 2).reshape({batch, tokens, -1}));
}

namespace {
// (B, C*T, H) dancer-major tokens -> those of every dancer's last `count` frames, (B, C*count, H);
// a view when count = T.
torch::Tensor last_frames(const torch::Tensor& tokens, int64_t frames, int64_t count) {
  const auto batch = tokens.size(0), dancers = tokens.size(1) / frames, hidden = tokens.size(2);
  return tokens.reshape({batch, dancers, frames, hidden})
      .narrow(2, frames - count, count)
      .reshape({batch, -1, hidden});
}
}  // namespace

torch::Tensor TrajectoryAttentionImpl::forward(const torch::Tensor& tokens, const torch::Tensor& music, int64_t frames,
                                               const torch::Tensor& present, int64_t outputs) {
  const auto count = outputs > 0 ? outputs : frames;
  if (count == frames && ops::every_frame_attention(is_training())) {
    return forward_every_frame(tokens, music, frames, present);
  }
  const auto normed = norm_attention_(tokens);
  // Keys are every frame; queries, the residual and the MLP only the output frames.
  const auto queries = last_frames(normed + music, frames, count);
  const auto h = last_frames(tokens, frames, count) + dropout_(causal_attention(queries, normed, frames, present));
  // The MLP works per token: in inference its rows go to the threads in chunks. Dropout stays
  // outside, where its seed is drawn once, on this thread.
  const auto mlp = model::map_row_chunks(h.reshape({-1, h.size(-1)}), [&](const torch::Tensor& rows) {
    return mlp_->forward(norm_mlp_(rows));
  });
  return h + dropout_(mlp.view(h.sizes()));
}

torch::Tensor TrajectoryAttentionImpl::forward_every_frame(const torch::Tensor& tokens, const torch::Tensor& music,
                                                           int64_t frames, const torch::Tensor& present) {
  const auto batch = tokens.size(0), count = tokens.size(1), hidden = tokens.size(2);
  const auto token_rows = tokens.reshape({-1, hidden});
  const double scale = 1.0 / std::sqrt(static_cast<double>(hidden / heads_));
  const auto project = key_value_projection();
  // [q | k | v] per token, (B, N, 3H); q = scale (x_q W^T + b) as in causal_attention.
  const auto projected = model::map_row_chunks(token_rows, music.reshape({-1, hidden}),
                                               [&](const torch::Tensor& rows, const torch::Tensor& music_rows) {
                                                 const auto normed = norm_attention_(rows);
                                                 const auto q = torch::addmm(query_->bias, normed + music_rows,
                                                                             query_->weight.t(), scale, scale);
                                                 return torch::cat({q, project(normed)}, 1);
                                               })
                             .view({batch, count, 3 * hidden});
  const auto y = causal_trajectory_attention(split_heads(projected.narrow(-1, 0, hidden)),
                                             split_heads(projected.narrow(-1, hidden, hidden)),
                                             split_heads(projected.narrow(-1, 2 * hidden, hidden)), lag_bias_,
                                             present, frames);  // (B, heads, N, d), token-major memory
  return model::map_row_chunks(token_rows, y.transpose(1, 2).reshape({-1, hidden}),
                               [&](const torch::Tensor& rows, const torch::Tensor& attended) {
                                 const auto h = rows + out_->forward(attended);
                                 return h + mlp_->forward(norm_mlp_(h));
                               })
      .view({batch, count, hidden});
}

TrajectoryEncoderImpl::TrajectoryEncoderImpl(const DbnConfig& c) {
  lstm_ = register_module("lstm", nn::LSTM(nn::LSTMOptions(2, c.hidden).num_layers(c.lstm_layers).batch_first(true)));
  identity_ = register_module("identity", nn::Embedding(c.max_dancers, c.hidden));
  blocks_ = register_module("blocks", nn::ModuleList());
  for (int64_t m = 0; m < c.blocks; ++m) blocks_->push_back(TrajectoryAttention(c));
  norm_out_ = register_module("norm_out", nn::LayerNorm(nn::LayerNormOptions({c.hidden})));
}

torch::Tensor TrajectoryEncoderImpl::forward(const torch::Tensor& trajectories, const torch::Tensor& music,
                                             const torch::Tensor& present, int64_t outputs) {
  const auto batch = trajectories.size(0), dancers = trajectories.size(1), frames = trajectories.size(2);
  // P: each dancer's own path through time, (B*C, T, 2) -> (B*C, T, H); batch_first output is not contiguous.
  const auto paths = run_temporal_lstm(lstm_, trajectories.reshape({batch * dancers, frames, 2}));
  const auto hidden = paths.size(-1);
  const auto identity = identity_->weight.narrow(0, 0, dancers).view({1, dancers, 1, hidden});
  const auto temporal = sinusoidal_encoding(frames, hidden, paths.options()).view({1, 1, frames, hidden});
  // Tokens dancer-major: token d*T + t is dancer d at frame t.
  auto tokens = (paths.reshape({batch, dancers, frames, hidden}) + identity + temporal)
                    .reshape({batch, dancers * frames, hidden});
  const auto token_music =
      music.unsqueeze(1).expand({batch, dancers, frames, hidden}).reshape({batch, dancers * frames, hidden});
  // Causality lets the last block compute only the output frames: earlier frames never see them.
  for (size_t m = 0; m < blocks_->size(); ++m) {
    const bool last = m + 1 == blocks_->size();
    tokens = blocks_[m]->as<TrajectoryAttentionImpl>()->forward(tokens, token_music, frames, present,
                                                                last ? outputs : 0);
  }
  return norm_out_(tokens).reshape({batch, dancers, outputs, hidden});
}

MlpDecoderImpl::MlpDecoderImpl(const DbnConfig& c) {
  const auto h = c.hidden;
  mlp_ =
      register_module("mlp", nn::Sequential(nn::Linear(2 * h, 2 * h), nn::LeakyReLU(), nn::Linear(2 * h, 2 * h),
                                            nn::LeakyReLU(), nn::Linear(2 * h, h), nn::LeakyReLU(), nn::Linear(h, 2)));
}

torch::Tensor MlpDecoderImpl::forward(const torch::Tensor& features) { return model::apply_to_rows(mlp_, features); }

DanceBeatNavigatorImpl::DanceBeatNavigatorImpl(const DbnConfig& config) : config_(config) {
  config_.validate();
  music_encoder_ = register_module("music_encoder", MusicEncoder(config_));
  trajectory_encoder_ = register_module("trajectory_encoder", TrajectoryEncoder(config_));
  decoder_ = register_module("decoder", MlpDecoder(config_));
}

void DanceBeatNavigatorImpl::check_inputs(const torch::Tensor& trajectories, const torch::Tensor& music,
                                          const torch::Tensor& present, int64_t outputs) const {
  std::ostringstream problem;
  if (trajectories.dim() != 4 || trajectories.size(3) != 2) {
    problem << "trajectories must be (batch, dancers, frames, 2), got " << trajectories.sizes();
  } else if (trajectories.size(1) < 1 || trajectories.size(1) > config_.max_dancers) {
    problem << "this model takes 1.." << config_.max_dancers << " dancers, got " << trajectories.size(1);
  } else if (trajectories.size(2) < 1 || trajectories.size(2) > config_.window) {
    problem << "this model takes 1.." << config_.window << " frames per call, got " << trajectories.size(2);
  } else if (outputs < 0 || outputs > trajectories.size(2)) {
    problem << "outputs must be 0 (all) or 1.." << trajectories.size(2) << " frames, got " << outputs;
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
                                              const torch::Tensor& present, int64_t outputs) {
  check_inputs(trajectories, music, present, outputs);
  const auto batch = trajectories.size(0), dancers = trajectories.size(1), frames = trajectories.size(2);
  const auto count = outputs > 0 ? outputs : frames, first = frames - count;
  const auto m = music_encoder_(music);  // (B, T + step, H)
  const auto features = trajectory_encoder_(trajectories, m.narrow(1, 0, frames), present, count);  // (B, C, n, H)
  // The music of the frame being predicted, t + step, for every dancer.
  const auto target_music =
      m.narrow(1, config_.step + first, count).unsqueeze(1).expand({batch, dancers, count, m.size(-1)});
  return decoder_(torch::cat({features, target_music}, -1));  // (B, C, n, 2)
}

}  // namespace troupe::dbn
