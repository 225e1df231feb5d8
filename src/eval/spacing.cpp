#include "eval/spacing.h"

#include "core/error.h"
#include "eval/vector_ops.h"

namespace troupe::eval {
namespace F = torch::nn::functional;
using torch::indexing::Ellipsis;
using torch::indexing::Slice;

namespace {

// LODGE's thresholds (§9), metres and metres per frame.
constexpr double kToeLevelTolerance = 0.02;
constexpr double kAnkleContactHeight = 0.08;
constexpr double kToeContactHeight = 0.05;
constexpr double kSlideStep = 0.01;

void require_joints(const torch::Tensor& joints, const char* what) {
  if (joints.dim() < 3 || joints.size(-2) != 24 || joints.size(-1) != 3)
    throw Error(std::string(what) + ": expected joints (..., T, 24, 3)");
}

void require_group(const torch::Tensor& group, const char* what) {
  if (group.dim() != 4 || group.size(2) != 24 || group.size(3) != 3)
    throw Error(std::string(what) + ": expected a group (C, T, 24, 3)");
}

torch::Tensor floor_distance(const torch::Tensor& a, const torch::Tensor& b) { return row_norm(a - b); }

// Pelvis floor positions (C, T, 2).
torch::Tensor root_floor_positions(const torch::Tensor& group) {
  return group.to(torch::kFloat64).index({Slice(), Slice(), 0, Slice(0, 2)});
}

// Whether one foot slides at each contact frame (§9 step 3): (..., T) bool.
torch::Tensor sliding(const torch::Tensor& joints, int64_t ankle, int64_t toe) {
  const auto feet = joints.index({Ellipsis, torch::tensor({ankle, toe}), Slice(0, 2)});  // (..., T, 2, 2)
  const auto step = F::pad(torch::diff(feet, 1, -3), F::PadFuncOptions({0, 0, 0, 0, 0, 1}));
  return (step.mean(-1).abs() > kSlideStep).any(-1);
}

torch::Tensor ratio_of_sliding_contacts(const torch::Tensor& contact, const torch::Tensor& slides) {
  const auto contacts = contact.sum(-1).to(torch::kFloat64);
  const auto slid = (contact & slides).sum(-1).to(torch::kFloat64);
  return torch::where(contacts > 0, slid / contacts.clamp_min(1.0), torch::zeros_like(contacts));
}

}  // namespace

FootSkating foot_skating_ratio(const torch::Tensor& joints_zup) {
  require_joints(joints_zup, "foot skating");
  auto joints = joints_zup.to(torch::kFloat64);
  const auto height = joints.select(-1, 2);  // (..., T, 24)
  const auto left_toe = height.index({Ellipsis, 0, 10}), right_toe = height.index({Ellipsis, 0, 11});
  const auto ground = torch::where((left_toe - right_toe).abs() < kToeLevelTolerance, 0.5 * (left_toe + right_toe),
                                   torch::minimum(left_toe, right_toe));
  const auto grounded = height - ground.unsqueeze(-1).unsqueeze(-1);
  const auto contact = [&](int64_t ankle, int64_t toe) {
    return (grounded.select(-1, ankle) <= kAnkleContactHeight) & (grounded.select(-1, toe) <= kToeContactHeight);
  };
  return {ratio_of_sliding_contacts(contact(7, 10), sliding(joints, 7, 10)),
          ratio_of_sliding_contacts(contact(8, 11), sliding(joints, 8, 11))};
}

RootSpacing root_spacing(const torch::Tensor& group_zup, double close_distance) {
  require_group(group_zup, "root spacing");
  const int64_t C = group_zup.size(0);
  if (C < 2) throw Error("root spacing: needs at least 2 dancers");
  const auto roots = root_floor_positions(group_zup);
  const auto pairs = torch::triu_indices(C, C, 1);
  const auto distance = floor_distance(roots.index_select(0, pairs[0]), roots.index_select(0, pairs[1]));  // (P, T)
  const auto closest_per_frame = std::get<0>(distance.min(0));
  return {closest_per_frame.min().item<double>(),
          (closest_per_frame < close_distance).to(torch::kFloat64).mean().item<double>()};
}

FloorMotion floor_motion(const torch::Tensor& group_zup, double fps, const Stage& stage) {
  require_group(group_zup, "floor motion");
  if (group_zup.size(1) < 3) throw Error("floor motion: needs at least 3 frames");
  const auto roots = root_floor_positions(group_zup);  // (C, T, 2)
  const auto velocity = torch::diff(roots, 1, 1) * fps;
  const auto off_stage = (roots.select(-1, 0).abs() > stage.half_width) | (roots.select(-1, 1).abs() > stage.half_depth);
  return {row_norm(velocity), row_norm(torch::diff(velocity, 1, 1) * fps), off_stage};
}

FormationFidelity formation_fidelity(const torch::Tensor& group_zup, const torch::Tensor& requested_xy) {
  require_group(group_zup, "formation fidelity");
  const auto roots = root_floor_positions(group_zup);
  if (requested_xy.sizes() != roots.sizes())
    throw Error("formation fidelity: the requested trajectory must be (C, T, 2) like the motion");
  const auto distance = floor_distance(roots, requested_xy.to(torch::kFloat64));
  return {distance.mean().item<double>(), distance.max().item<double>()};
}

torch::Tensor freezing_rate(const torch::Tensor& joints_zup, const FreezingOptions& options) {
  require_joints(joints_zup, "freezing rate");
  const auto joints = joints_zup.to(torch::kFloat64);
  const auto fastest = std::get<0>(row_norm(torch::diff(joints, 1, -3)).max(-1));
  const auto slow = (fastest * options.fps < options.speed).to(torch::kFloat64);  // (..., T-1) per step
  // A run of min_frames frames spans min_frames - 1 steps; a step is frozen if some all-slow
  // window of that many steps covers it.
  const int64_t run = std::max<int64_t>(options.min_frames - 1, 1);
  if (slow.size(-1) < run) return torch::zeros(slow.sizes().slice(0, slow.dim() - 1), torch::kFloat64);
  const auto window_all_slow = std::get<0>(slow.unfold(-1, run, 1).min(-1));
  const auto padded = F::pad(window_all_slow, F::PadFuncOptions({run - 1, run - 1}));
  const auto frozen = std::get<0>(padded.unfold(-1, run, 1).max(-1));
  return frozen.mean(-1);
}

}  // namespace troupe::eval
