#include "eval/pfc.h"

#include "core/error.h"
#include "eval/vector_ops.h"

namespace troupe::eval {
using torch::indexing::Ellipsis;
using torch::indexing::None;
using torch::indexing::Slice;

namespace {

// Horizontal speed (m/frame) of joint j at frames 2..S-1: (..., S-2).
torch::Tensor horizontal_speed(const torch::Tensor& joints, int64_t j) {
  const auto p = joints.select(-2, j).index({Ellipsis, Slice(), Slice(0, 2)});
  return row_norm(torch::diff(p, 1, -2).index({Ellipsis, Slice(1, None), Slice()}));
}

// Pelvis acceleration magnitude with the downward part dropped, over its sequence maximum: (..., S-2).
torch::Tensor normalised_root_acceleration(const torch::Tensor& joints) {
  const auto root = joints.select(-2, 0);
  const auto velocity = torch::diff(root, 1, -2) / kPfcFrameTime;
  auto acceleration = torch::diff(velocity, 1, -2) / kPfcFrameTime;
  acceleration = torch::cat(
      {acceleration.index({Ellipsis, Slice(0, 2)}), acceleration.index({Ellipsis, Slice(2, 3)}).clamp_min(0.0)}, -1);
  const auto magnitude = row_norm(acceleration);
  const auto peak = std::get<0>(magnitude.max(-1, true));
  return torch::where(peak > 0, magnitude / peak, torch::zeros_like(magnitude));
}

}  // namespace

torch::Tensor physical_foot_contact(const torch::Tensor& joints_zup) {
  if (joints_zup.dim() < 3 || joints_zup.size(-2) != 24 || joints_zup.size(-1) != 3)
    throw Error("PFC: expected joints (..., S, 24, 3)");
  if (joints_zup.size(-3) < 3) throw Error("PFC: needs at least 3 frames");
  const auto joints = joints_zup.to(torch::kFloat64);
  // EDGE's feet: left ankle 7, left toe 10, right ankle 8, right toe 11.
  const auto left = torch::minimum(horizontal_speed(joints, 7), horizontal_speed(joints, 10));
  const auto right = torch::minimum(horizontal_speed(joints, 8), horizontal_speed(joints, 11));
  return kPfcScale * (left * right * normalised_root_acceleration(joints)).mean(-1);
}

}  // namespace troupe::eval
