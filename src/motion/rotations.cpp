#include "motion/rotations.h"

namespace troupe::motion {
using torch::indexing::Ellipsis;
using torch::indexing::Slice;

namespace {

torch::Tensor component(const torch::Tensor& t, int64_t i) { return t.select(-1, i); }

// Below this angle the sin/angle ratios use their Taylor series (exact to float precision).
constexpr double kSmallAngle = 1e-4;

// sqrt(max(x, 0)) whose gradient is 0 (not NaN) where x <= 0.
torch::Tensor sqrt_positive_part(const torch::Tensor& x) {
  const auto positive = x > 0;
  return torch::where(positive, torch::sqrt(torch::where(positive, x, torch::ones_like(x))), torch::zeros_like(x));
}

// |v| with a finite gradient at v = 0.
torch::Tensor safe_norm(const torch::Tensor& squared_norm) { return sqrt_positive_part(squared_norm); }

// Flips quaternions to the hemisphere w >= 0 (q and -q are the same rotation).
torch::Tensor standardize(const torch::Tensor& q) {
  return torch::where(component(q, 0).unsqueeze(-1) < 0, -q, q);
}

}  // namespace

torch::Tensor axis_angle_to_quaternion(const torch::Tensor& axis_angle) {
  const auto squared = (axis_angle * axis_angle).sum(-1, /*keepdim=*/true);
  const auto angle = safe_norm(squared);
  const auto small = angle < kSmallAngle;
  const auto half = 0.5 * angle;
  // sin(angle/2)/angle, and its series 1/2 - angle^2/48 near 0 (written in `squared` so the
  // gradient at the zero rotation is exact).
  const auto sin_half_over_angle =
      torch::where(small, 0.5 - squared / 48.0, torch::sin(half) / torch::where(small, torch::ones_like(angle), angle));
  return torch::cat({torch::cos(half), axis_angle * sin_half_over_angle}, -1);
}

torch::Tensor quaternion_to_axis_angle(const torch::Tensor& quaternion) {
  const auto q = standardize(quaternion);
  const auto xyz = q.index({Ellipsis, Slice(1, 4)});
  const auto sin_half = safe_norm((xyz * xyz).sum(-1, true));
  const auto half = torch::atan2(sin_half, q.index({Ellipsis, Slice(0, 1)}));
  const auto angle = 2.0 * half;
  const auto small = angle < kSmallAngle;
  const auto sin_half_over_angle =
      torch::where(small, 0.5 - angle * angle / 48.0, sin_half / torch::where(small, torch::ones_like(angle), angle));
  return xyz / sin_half_over_angle;
}

torch::Tensor quaternion_to_matrix(const torch::Tensor& quaternion) {
  const auto w = component(quaternion, 0), x = component(quaternion, 1), y = component(quaternion, 2),
             z = component(quaternion, 3);
  const auto two_s = 2.0 / (quaternion * quaternion).sum(-1);
  const auto rows = torch::stack({1 - two_s * (y * y + z * z), two_s * (x * y - z * w), two_s * (x * z + y * w),
                                  two_s * (x * y + z * w), 1 - two_s * (x * x + z * z), two_s * (y * z - x * w),
                                  two_s * (x * z - y * w), two_s * (y * z + x * w), 1 - two_s * (x * x + y * y)},
                                 -1);
  auto shape = quaternion.sizes().vec();
  shape.back() = 3;
  shape.push_back(3);
  return rows.reshape(shape);
}

torch::Tensor matrix_to_quaternion(const torch::Tensor& matrix) {
  const auto m = [&](int64_t r, int64_t c) { return matrix.select(-2, r).select(-1, c); };
  // |w|, |x|, |y|, |z| from the diagonal; then each of the four candidate quaternions built around
  // one of them. The candidate whose pivot is largest is the numerically stable one (also at 180°).
  const auto q_abs = sqrt_positive_part(torch::stack({1 + m(0, 0) + m(1, 1) + m(2, 2), 1 + m(0, 0) - m(1, 1) - m(2, 2),
                                                      1 - m(0, 0) + m(1, 1) - m(2, 2), 1 - m(0, 0) - m(1, 1) + m(2, 2)},
                                                     -1));
  const auto sq = [&](int64_t i) { return component(q_abs, i).pow(2); };
  const auto candidates = torch::stack(
      {torch::stack({sq(0), m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1)}, -1),
       torch::stack({m(2, 1) - m(1, 2), sq(1), m(1, 0) + m(0, 1), m(0, 2) + m(2, 0)}, -1),
       torch::stack({m(0, 2) - m(2, 0), m(1, 0) + m(0, 1), sq(2), m(1, 2) + m(2, 1)}, -1),
       torch::stack({m(1, 0) - m(0, 1), m(2, 0) + m(0, 2), m(2, 1) + m(1, 2), sq(3)}, -1)},
      -2);  // (..., 4 candidates, 4)
  const auto scaled = candidates / (2.0 * q_abs.unsqueeze(-1).clamp_min(0.1));
  auto index_shape = q_abs.sizes().vec();
  index_shape.back() = 1;
  index_shape.push_back(4);
  const auto best = q_abs.argmax(-1).unsqueeze(-1).unsqueeze(-1).expand(index_shape);
  return standardize(scaled.gather(-2, best).squeeze(-2));
}

torch::Tensor axis_angle_to_matrix(const torch::Tensor& axis_angle) {
  return quaternion_to_matrix(axis_angle_to_quaternion(axis_angle));
}

torch::Tensor matrix_to_axis_angle(const torch::Tensor& matrix) {
  return quaternion_to_axis_angle(matrix_to_quaternion(matrix));
}

torch::Tensor matrix_to_rot6d(const torch::Tensor& matrix) {
  auto shape = matrix.sizes().vec();
  shape.pop_back();
  shape.back() = 6;
  return matrix.index({Ellipsis, Slice(0, 2), Slice()}).reshape(shape);
}

torch::Tensor rot6d_to_matrix(const torch::Tensor& rot6d) {
  namespace F = torch::nn::functional;
  const auto a1 = rot6d.index({Ellipsis, Slice(0, 3)});
  const auto a2 = rot6d.index({Ellipsis, Slice(3, 6)});
  const auto opts = F::NormalizeFuncOptions().dim(-1);
  const auto b1 = F::normalize(a1, opts);
  const auto b2 = F::normalize(a2 - (b1 * a2).sum(-1, true) * b1, opts);
  const auto b3 = torch::cross(b1, b2, -1);
  return torch::stack({b1, b2, b3}, -2);
}

torch::Tensor quaternion_multiply(const torch::Tensor& a, const torch::Tensor& b) {
  const auto aw = component(a, 0), ax = component(a, 1), ay = component(a, 2), az = component(a, 3);
  const auto bw = component(b, 0), bx = component(b, 1), by = component(b, 2), bz = component(b, 3);
  return torch::stack({aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                       aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw},
                      -1);
}

torch::Tensor quaternion_conjugate(const torch::Tensor& quaternion) {
  return quaternion * torch::tensor({1.0, -1.0, -1.0, -1.0}, quaternion.options());
}

torch::Tensor quaternion_slerp(const torch::Tensor& from, const torch::Tensor& to, const torch::Tensor& t) {
  auto dot = (from * to).sum(-1, true);
  const auto target = torch::where(dot < 0, -to, to);  // take the short way round
  dot = dot.abs().clamp_max(1.0);
  const auto tt = t.unsqueeze(-1);
  const auto theta = torch::acos(dot);
  const auto sin_theta = torch::sin(theta);
  // Nearly parallel quaternions: sin(theta) -> 0, so interpolate linearly and renormalize.
  const auto nearly_parallel = dot > 0.9995;
  const auto safe_sin = torch::where(nearly_parallel, torch::ones_like(sin_theta), sin_theta);
  const auto spherical = (torch::sin((1 - tt) * theta) * from + torch::sin(tt * theta) * target) / safe_sin;
  const auto linear = (1 - tt) * from + tt * target;
  const auto mixed = torch::where(nearly_parallel, linear, spherical);
  return mixed / mixed.norm(2, -1, true);
}

}  // namespace troupe::motion
