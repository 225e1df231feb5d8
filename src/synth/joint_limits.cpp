#include "synth/joint_limits.h"

#include <sstream>

#include "motion/rotations.h"
#include "motion/skeleton.h"

namespace troupe::synth {
using torch::indexing::Ellipsis;

namespace {

constexpr AngleRange kFree{-1000, 1000};

JointLimit mirrored(const JointLimit& left) {
  return {left.x, {-left.y.hi, -left.y.lo}, {-left.z.hi, -left.z.lo}};
}

// Ranges from clinical range-of-motion tables, rounded outwards a little: a dancer is more supple than the
// average adult, but nobody's knee or elbow bends backwards.
std::array<JointLimit, 24> make_limits() {
  const JointLimit hip{{-125, 30}, {-45, 45}, {-30, 50}};
  const JointLimit knee{{-5, 150}, {-30, 30}, {-10, 10}};
  const JointLimit ankle{{-40, 50}, {-30, 30}, {-25, 25}};  // 40 degrees of loaded dorsiflexion
  const JointLimit toes{{-40, 30}, {-15, 15}, {-15, 15}};
  // Per spine joint; the three together give up to +-45 degrees of twist.
  const JointLimit spine{{-20, 30}, {-15, 15}, {-20, 20}};
  const JointLimit neck{{-30, 40}, {-40, 40}, {-30, 30}};
  const JointLimit head{{-30, 35}, {-45, 45}, {-25, 25}};
  const JointLimit collar{{-20, 20}, {-25, 25}, {-15, 30}};
  const JointLimit shoulder{{-90, 90}, {-110, 50}, {-90, 85}};
  const JointLimit elbow{{-90, 90}, {-150, 5}, {-15, 15}};
  const JointLimit wrist{{-60, 60}, {-70, 70}, {-35, 35}};
  const JointLimit hand{{-30, 30}, {-30, 30}, {-30, 30}};
  return {JointLimit{kFree, kFree, kFree},
          hip,      mirrored(hip),      spine, knee,  mirrored(knee),  spine, ankle, mirrored(ankle),
          spine,    toes,               mirrored(toes),                  neck,  collar, mirrored(collar),
          head,     shoulder,           mirrored(shoulder),              elbow, mirrored(elbow),
          wrist,    mirrored(wrist),    hand,  mirrored(hand)};
}

// (24, 3) lower and upper bounds in the (x, y, z) order of joint_angles_yzx.
std::pair<torch::Tensor, torch::Tensor> bound_tensors() {
  std::vector<double> lo, hi;
  for (const auto& limit : smpl_joint_limits())
    for (const auto& range : {limit.x, limit.y, limit.z}) {
      lo.push_back(range.lo);
      hi.push_back(range.hi);
    }
  return {torch::tensor(lo, torch::kFloat64).reshape({24, 3}), torch::tensor(hi, torch::kFloat64).reshape({24, 3})};
}

}  // namespace

const std::array<JointLimit, 24>& smpl_joint_limits() {
  static const auto limits = make_limits();
  return limits;
}

torch::Tensor joint_angles_yzx(const torch::Tensor& poses) {
  TORCH_CHECK(poses.dim() >= 2 && poses.size(-2) == motion::kSmplJoints && poses.size(-1) == 3,
              "joint_angles_yzx: poses must be (..., 24, 3), got ", poses.sizes());
  const auto R = motion::axis_angle_to_matrix(poses.to(torch::kFloat64));
  const auto at = [&](int r, int c) { return R.index({Ellipsis, r, c}); };
  // R = Ry(y) Rz(z) Rx(x) has R10 = sin z, R00 = cos y cos z, R20 = -sin y cos z, R11 = cos z cos x,
  // R12 = -cos z sin x. At z = +-90 degrees only y + x (or y - x) is defined: give it all to x.
  const auto z = torch::asin(at(1, 0).clamp(-1.0, 1.0));
  const auto regular = torch::cos(z) > 1e-9;
  const auto y = torch::where(regular, torch::atan2(-at(2, 0), at(0, 0)), torch::zeros_like(z));
  const auto x = torch::where(regular, torch::atan2(-at(1, 2), at(1, 1)), torch::atan2(at(2, 1), at(2, 2)));
  return torch::stack({x, y, z}, -1) * (180.0 / M_PI);
}

JointLimitReport check_joint_limits(const torch::Tensor& poses) {
  const auto angles = joint_angles_yzx(poses).reshape({-1, motion::kSmplJoints, 3});
  const auto [lo, hi] = bound_tensors();
  const auto excess = torch::clamp_min(torch::maximum(lo - angles, angles - hi), 0.0);
  JointLimitReport report;
  report.frames = angles.size(0);
  report.violations = (excess > 1e-6).sum().item<int64_t>();
  if (report.violations == 0) return report;
  const int64_t flat = excess.argmax().item<int64_t>();
  report.worst.frame = flat / (motion::kSmplJoints * 3);
  report.worst.joint = static_cast<int>((flat / 3) % motion::kSmplJoints);
  report.worst.axis = "xyz"[flat % 3];
  report.worst.angle = angles.reshape(-1)[flat].item<double>();
  report.worst.excess = excess.reshape(-1)[flat].item<double>();
  return report;
}

std::string JointLimitReport::summary() const {
  std::ostringstream out;
  if (ok()) {
    out << "ok (" << frames << " frames)";
    return out.str();
  }
  out << violations << " violations; worst: joint " << worst.joint << " ("
      << motion::smpl_skeleton().names[static_cast<size_t>(worst.joint)] << ") axis " << worst.axis << " = "
      << worst.angle << " deg at frame " << worst.frame << " (" << worst.excess << " deg over)";
  return out.str();
}

}  // namespace troupe::synth
