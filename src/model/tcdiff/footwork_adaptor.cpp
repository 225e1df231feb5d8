#include "model/tcdiff/footwork_adaptor.h"

#include "motion/representation.h"

namespace troupe::tcdiff {
namespace nn = torch::nn;
using torch::indexing::Slice;

std::vector<int64_t> lower_body_channels() {
  std::vector<int64_t> channels = {0, 1, 2, 3, 6};  // contacts, root height
  for (int64_t joint : {0, 1, 2, 4, 5, 7, 8, 10, 11})
    for (int64_t k = 0; k < 6; ++k) channels.push_back(motion::kRot6dBegin + 6 * joint + k);
  return channels;
}

ConcatSquashLinearImpl::ConcatSquashLinearImpl(int64_t in, int64_t out, int64_t context) {
  layer_ = register_module("layer", nn::Linear(in, out));
  gate_ = register_module("gate", nn::Linear(context, out));
  bias_ = register_module("bias", nn::Linear(nn::LinearOptions(context, out).bias(false)));
}

torch::Tensor ConcatSquashLinearImpl::forward(const torch::Tensor& x, const torch::Tensor& context) {
  return layer_(x) * torch::sigmoid(gate_(context)) + bias_(context);
}

FootworkAdaptorImpl::FootworkAdaptorImpl(const TcdiffConfig& config) {
  const int64_t d = config.latent_dim;
  displacement_embedding_ = register_module("displacement_embedding", nn::Linear(2, d));
  to_context_ = register_module("to_context", nn::Linear(3 * d, config.context_dim));
  input_ = register_module("input", nn::Linear(config.frame_dim, config.csl_dim));
  layers_ = register_module("layers", nn::ModuleList());
  for (int64_t i = 0; i < config.csl_layers; ++i) {
    const int64_t out = i + 1 == config.csl_layers ? config.frame_dim : config.csl_dim;
    layers_->push_back(ConcatSquashLinear(config.csl_dim, out, config.context_dim));
  }
  lower_body_ = register_buffer("lower_body", torch::tensor(lower_body_channels(), torch::kLong));
}

torch::Tensor FootworkAdaptorImpl::context_of(const torch::Tensor& time, const torch::Tensor& music,
                                              const torch::Tensor& displacement) {
  namespace F = torch::nn::functional;
  const int64_t d = time.size(-1);
  const auto& w = to_context_->weight;  // (d_ctx, 3d): [time | music | displacement] blocks
  const auto w_displacement = w.narrow(1, 2 * d, d);
  const auto per_sample = F::linear(time, w.narrow(1, 0, d), to_context_->bias);  // (B, d_ctx)
  const auto per_frame = F::linear(music, w.narrow(1, d, d));                     // (B, S, d_ctx)
  const auto per_token = F::linear(displacement, w_displacement.mm(displacement_embedding_->weight),
                                   torch::mv(w_displacement, displacement_embedding_->bias));  // (B, C, S, d_ctx)
  return per_token + per_frame.unsqueeze(1) + per_sample.unsqueeze(1).unsqueeze(1);
}

torch::Tensor FootworkAdaptorImpl::forward(const torch::Tensor& raw, const torch::Tensor& time,
                                           const torch::Tensor& music, const torch::Tensor& trajectory) {
  // v_t = p_t - p_{t-1} per dancer, v_0 = 0: the footwork each dancer's path asks for. Taken
  // in the trajectory's dtype (fp32 under a bf16 model), then rounded once to the model's.
  const auto displacement = torch::cat({torch::zeros_like(trajectory.narrow(2, 0, 1)), torch::diff(trajectory, 1, 2)}, 2)
                                .to(raw.scalar_type());
  const auto context = context_of(time, music, displacement);  // (B, C, S, d_ctx)
  auto h = input_(raw);
  for (size_t i = 0; i < layers_->size(); ++i) {
    h = layers_->at<ConcatSquashLinearImpl>(i).forward(h, context);
    if (i + 1 < layers_->size()) h = torch::leaky_relu(h, 0.01);
  }
  // The adapted motion a = r + h replaces r on the lower body: x0 = r + lower * h, exactly (h is
  // added where the mask is 1 and multiplied by 0 elsewhere), in one pass instead of a gather and
  // a scatter of 59 strided channels (docs/tcdiff_kernels.md, "Footwork Adaptor").
  const auto lower = torch::zeros({raw.size(-1)}, raw.options()).index_fill_(0, lower_body_, 1);
  return torch::addcmul(raw, h, lower);
}

}  // namespace troupe::tcdiff
