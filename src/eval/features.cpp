#include "eval/features.h"

#include <cmath>
#include <vector>

#include "core/error.h"
#include "eval/vector_ops.h"

namespace troupe::eval {
namespace F = torch::nn::functional;
using torch::indexing::Ellipsis;
using torch::indexing::Slice;

namespace {

void require_frames(const torch::Tensor& joints, int64_t minimum, const char* what) {
  if (joints.dim() < 3 || joints.size(-1) != 3) throw Error(std::string(what) + ": expected joints (..., T, J, 3)");
  if (joints.size(-3) < minimum)
    throw Error(std::string(what) + ": needs at least " + std::to_string(minimum) + " frames, got " +
                std::to_string(joints.size(-3)));
}

torch::Tensor frames(const torch::Tensor& x, int64_t begin, int64_t end) {
  return x.index({Ellipsis, Slice(begin, end), Slice(), Slice()});
}

// Mean of x[m] over the clipped window m ∈ [n-w, n+w] ∩ [0, L-1], for n = 0..out_len-1 along the
// time axis (-3). This is the "keep only the valid terms, divide by their count" rule of §2.1;
// an empty window gives 0.
torch::Tensor clipped_window_mean(const torch::Tensor& x, int64_t w, int64_t out_len) {
  const int64_t length = x.size(-3);
  const auto pad = F::PadFuncOptions({0, 0, 0, 0, w, out_len + w - length});
  const auto window_sum = [&](const torch::Tensor& t) { return F::pad(t, pad).unfold(-3, 2 * w + 1, 1).sum(-1); };
  const auto count = window_sum(torch::ones({length, 1, 1}, x.options()));
  return window_sum(x) / count.clamp_min(1.0);
}

}  // namespace

torch::Tensor smoothed_velocity(const torch::Tensor& yup, const KineticOptions& options) {
  require_frames(yup, 2, "kinetic features");
  const int64_t T = yup.size(-3);
  // d[m] = p[m+1] - p[m] is the difference "p[k] - p[k-1]" of §2.1 with k = m + 1.
  const auto differences = frames(yup, 1, T) - frames(yup, 0, T - 1);
  return clipped_window_mean(differences, options.window, T - 1) / options.frame_time;
}

torch::Tensor smoothed_acceleration(const torch::Tensor& yup, const KineticOptions& options) {
  require_frames(yup, 2, "kinetic features");
  const int64_t T = yup.size(-3);
  const double dt = options.frame_time;
  const auto next = frames(yup, 2, T), here = frames(yup, 1, T - 1), previous = frames(yup, 0, T - 2);
  const auto v2 = (next - here) / dt;
  // The bug divides only the previous position by Δt: v1 = p[k] - p[k-1]/Δt (§2.1).
  const auto v1 = options.buggy_acceleration ? here - previous / dt : (here - previous) / dt;
  // Term k = 1..T-2 sits at index k-1; output frame i = 1..T-1 at index i-1, same window offsets.
  return clipped_window_mean((v2 - v1) / dt, options.window, T - 1);
}

torch::Tensor kinetic_terms_per_frame(const torch::Tensor& yup, const KineticOptions& options) {
  const auto v = smoothed_velocity(yup, options);
  const auto horizontal = v.select(-1, 0).square() + v.select(-1, 2).square();
  const auto vertical = v.select(-1, 1).square();
  const auto expenditure = row_norm(smoothed_acceleration(yup, options));
  return torch::stack({horizontal, vertical, expenditure}, -1);
}

torch::Tensor kinetic_features(const torch::Tensor& yup, const KineticOptions& options) {
  return kinetic_terms_per_frame(yup, options).mean(-3).flatten(-2);
}

namespace {

// SMPL joint indices under the names manual.py uses (metrics.md §1), then four pseudo-joints
// appended per frame (§2.2).
enum Joint : int64_t {
  kRoot = 0,
  kLHip = 1,
  kRHip = 2,
  kBelly = 3,
  kRKnee = 5,
  kLKnee = 4,
  kLAnkle = 7,
  kRAnkle = 8,
  kChest = 9,
  kLToes = 10,
  kRToes = 11,
  kNeck = 12,
  kLShoulder = 16,
  kRShoulder = 17,
  kLElbow = 18,
  kRElbow = 19,
  kLWrist = 20,
  kRWrist = 21,
  kZero = 24,
  kYUnit = 25,
  kMinusYUnit = 26,
  kYMin = 27
};

enum class Kind { kPlane, kNPlane, kAngle, kMove, kNMove, kFast };

struct Predicate {
  Kind kind;
  int64_t a, b, c, d;  // joints in the order of §2.2's argument lists (unused ones are 0)
  double lo, hi;       // threshold in lo for all kinds but kAngle, which uses (lo, hi) degrees
};

const std::vector<Predicate>& predicates() {
  constexpr double hl = kHumerusLength, sw = kShoulderWidth, hw = kHipWidth;
  static const std::vector<Predicate> table = {
      {Kind::kNMove, kNeck, kRHip, kLHip, kRWrist, 1.8 * hl, 0},
      {Kind::kNMove, kNeck, kLHip, kRHip, kLWrist, 1.8 * hl, 0},
      {Kind::kNPlane, kChest, kNeck, kNeck, kRWrist, 0.2 * hl, 0},
      {Kind::kNPlane, kChest, kNeck, kNeck, kLWrist, 0.2 * hl, 0},
      {Kind::kMove, kBelly, kChest, kChest, kRWrist, 1.8 * hl, 0},
      {Kind::kMove, kBelly, kChest, kChest, kLWrist, 1.8 * hl, 0},
      {Kind::kAngle, kRElbow, kRShoulder, kRElbow, kRWrist, 0, 110},
      {Kind::kAngle, kLElbow, kLShoulder, kLElbow, kLWrist, 0, 110},
      {Kind::kNPlane, kLShoulder, kRShoulder, kLWrist, kRWrist, 2.5 * sw, 0},
      {Kind::kMove, kLWrist, kRWrist, kRWrist, kLWrist, 1.4 * hl, 0},
      {Kind::kMove, kRWrist, kRoot, kLWrist, kRoot, 1.4 * hl, 0},
      {Kind::kMove, kLWrist, kRoot, kRWrist, kRoot, 1.4 * hl, 0},
      {Kind::kFast, kRWrist, 0, 0, 0, 2.5 * hl, 0},
      {Kind::kFast, kLWrist, 0, 0, 0, 2.5 * hl, 0},
      {Kind::kPlane, kRoot, kLHip, kLToes, kRAnkle, 0.38 * hl, 0},
      {Kind::kPlane, kRoot, kRHip, kRToes, kLAnkle, 0.38 * hl, 0},
      {Kind::kNPlane, kZero, kYUnit, kYMin, kRAnkle, 1.2 * hl, 0},
      {Kind::kNPlane, kZero, kYUnit, kYMin, kLAnkle, 1.2 * hl, 0},
      {Kind::kNPlane, kLHip, kRHip, kLAnkle, kRAnkle, 2.1 * hw, 0},
      {Kind::kAngle, kRKnee, kRHip, kRKnee, kRAnkle, 0, 110},
      {Kind::kAngle, kLKnee, kLHip, kLKnee, kLAnkle, 0, 110},
      {Kind::kFast, kRAnkle, 0, 0, 0, 2.5 * hl, 0},
      {Kind::kFast, kLAnkle, 0, 0, 0, 2.5 * hl, 0},
      {Kind::kAngle, kNeck, kRoot, kRShoulder, kRElbow, 25, 180},
      {Kind::kAngle, kNeck, kRoot, kLShoulder, kLElbow, 25, 180},
      {Kind::kAngle, kNeck, kRoot, kRHip, kRKnee, 50, 180},
      {Kind::kAngle, kNeck, kRoot, kLHip, kLKnee, 50, 180},
      {Kind::kPlane, kRAnkle, kNeck, kLAnkle, kRoot, 0.5 * hl, 0},
      {Kind::kAngle, kNeck, kRoot, kZero, kYUnit, 70, 110},
      {Kind::kNPlane, kZero, kMinusYUnit, kYMin, kRWrist, -1.2 * hl, 0},
      {Kind::kNPlane, kZero, kMinusYUnit, kYMin, kLWrist, -1.2 * hl, 0},
      {Kind::kFast, kRoot, 0, 0, 0, 2.3 * hl, 0},
  };
  return table;
}

// Joints (..., T, 24, 3) with the pseudo-joints zero, y_unit, minus_y_unit and
// y_min = (0, lowest joint height of the frame, 0) appended: (..., T, 28, 3).
torch::Tensor with_pseudo_joints(const torch::Tensor& yup) {
  const auto shape = yup.sizes().vec();
  auto constant = [&](double y) {
    auto sizes = shape;
    sizes[sizes.size() - 2] = 1;
    return torch::tensor({0.0, y, 0.0}, yup.options()).expand(sizes);
  };
  const auto lowest = std::get<0>(yup.select(-1, 1).min(-1, true));
  const auto y_min = torch::stack({torch::zeros_like(lowest), lowest, torch::zeros_like(lowest)}, -1);
  return torch::cat({yup, constant(0.0), constant(1.0), constant(-1.0), y_min}, -2);
}

// One predicate of §2.2 at every frame; `now`/`before` are frames t and t-1, (..., T-1, 28, 3).
// Degenerate directions give NaN, which compares false, as in numpy.
torch::Tensor holds(const Predicate& p, const torch::Tensor& now, const torch::Tensor& before) {
  const auto at = [&](int64_t joint) { return now.select(-2, joint); };
  const auto was = [&](int64_t joint) { return before.select(-2, joint); };
  switch (p.kind) {
    case Kind::kPlane: {
      const auto normal = torch::cross(at(p.c) - at(p.a), at(p.b) - at(p.a), -1);
      return row_dot(normal, at(p.d) - at(p.a)) / row_norm(normal) > p.lo;
    }
    case Kind::kNPlane: {
      const auto normal = at(p.b) - at(p.a);
      return row_dot(normal, at(p.d) - at(p.c)) / row_norm(normal) > p.lo;
    }
    case Kind::kAngle: {
      const auto u = at(p.b) - at(p.a), v = at(p.d) - at(p.c);
      const auto degrees = torch::acos((row_dot(u, v) / (row_norm(u) * row_norm(v))).clamp(-1.0, 1.0)) * (180.0 / M_PI);
      return (degrees > p.lo) & (degrees < p.hi);
    }
    case Kind::kMove: {  // the 4th joint is ignored, as in every public version (§2.2)
      const auto displacement = (at(p.c) - at(p.a)) - (was(p.c) - was(p.a));
      const auto direction = at(p.b) - at(p.a);
      return row_dot(displacement, direction) / row_norm(direction) / kGeometricFrameTime > p.lo;
    }
    case Kind::kNMove: {
      const auto displacement = (at(p.d) - at(p.a)) - (was(p.d) - was(p.a));
      const auto normal = torch::cross(at(p.c) - at(p.a), at(p.b) - at(p.a), -1);
      return row_dot(displacement, normal) / row_norm(normal) / kGeometricFrameTime > p.lo;
    }
    case Kind::kFast:
      return row_norm(at(p.a) - was(p.a)) / kGeometricFrameTime > p.lo;
  }
  throw Error("geometric features: unknown predicate");
}

}  // namespace

torch::Tensor geometric_features(const torch::Tensor& yup) {
  require_frames(yup, 2, "geometric features");
  if (yup.size(-2) != 24) throw Error("geometric features: expected 24 SMPL joints");
  const int64_t T = yup.size(-3);
  const auto joints = with_pseudo_joints(yup);
  const auto now = frames(joints, 1, T), before = frames(joints, 0, T - 1);
  std::vector<torch::Tensor> columns;
  for (const auto& p : predicates()) columns.push_back(holds(p, now, before).to(yup.scalar_type()));
  return torch::stack(columns, -1).mean(-2);
}

}  // namespace troupe::eval
