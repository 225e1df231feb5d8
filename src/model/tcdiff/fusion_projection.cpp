#include "model/tcdiff/fusion_projection.h"

#include "core/error.h"
#include "model/dancer_mask.h"

namespace troupe::tcdiff {
namespace nn = torch::nn;

FusionProjectionImpl::FusionProjectionImpl(const TcdiffConfig& config)
    : mode_(config.fusion), dancers_(config.dancers) {
  const int64_t d = config.latent_dim, hidden = config.fusion_hidden;
  const int64_t in = mode_ == FusionMode::kPaper ? dancers_ * d : 2 * d;
  const int64_t out = mode_ == FusionMode::kPaper ? dancers_ * d : d;
  mlp_ = register_module("mlp", nn::Sequential(nn::Linear(in, hidden), nn::ReLU(), nn::Linear(hidden, hidden),
                                               nn::ReLU(), nn::Linear(hidden, out)));
}

namespace {

// The mean over the real dancers of tokens (B, C, S, d): (B, 1, S, d).
torch::Tensor group_mean(const torch::Tensor& tokens, const torch::Tensor& present) {
  if (model::everyone_present(present)) return tokens.mean(1, /*keepdim=*/true);
  const auto real = present.sum(1).to(tokens.dtype()).view({-1, 1, 1, 1});
  return model::zero_absent(tokens, present).sum(1, /*keepdim=*/true) / real;
}

}  // namespace

torch::Tensor FusionProjectionImpl::forward(const torch::Tensor& tokens, const torch::Tensor& present) {
  const int64_t B = tokens.size(0), C = tokens.size(1), S = tokens.size(2), d = tokens.size(3);
  if (mode_ == FusionMode::kCountAgnostic) {
    const auto group = group_mean(tokens, present).expand_as(tokens);
    return mlp_->forward(torch::cat({tokens, group}, -1));
  }
  if (C != dancers_)
    throw Error("this model was built for " + std::to_string(dancers_) + " dancers (paper fusion), got " +
                std::to_string(C));
  const auto side_by_side = model::zero_absent(tokens, present).permute({0, 2, 1, 3}).reshape({B, S, C * d});
  return mlp_->forward(side_by_side).reshape({B, S, C, d}).permute({0, 2, 1, 3});
}

}  // namespace troupe::tcdiff
