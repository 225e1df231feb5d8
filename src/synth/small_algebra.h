#pragma once
// The choreography's small 3-D algebra: vectors, 3x3 rotation matrices and the scalar easing and
// modular helpers the body and the phrases are computed with. The per-frame work is a few dozen 3x3
// products: plain doubles keep it exact and cheap; tensors come in only for the output. Everything is
// inline so that the per-frame calls compile as they did when the choreography was one file.
#include <algorithm>
#include <cmath>

namespace troupe::synth::choreography {

constexpr double kDeg = M_PI / 180.0;

struct Vec3 {
  double x = 0, y = 0, z = 0;
};
inline Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(double s, const Vec3& a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalized(const Vec3& a) { return (1.0 / norm(a)) * a; }
inline Vec3 lerp(const Vec3& a, const Vec3& b, double s) { return a + s * (b - a); }
inline Vec3 horizontal(const Vec3& a) { return {a.x, 0, a.z}; }

struct Mat3 {
  double m[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
};
inline Mat3 operator*(const Mat3& a, const Mat3& b) {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
  return r;
}
inline Vec3 operator*(const Mat3& a, const Vec3& v) {
  return {a.m[0][0] * v.x + a.m[0][1] * v.y + a.m[0][2] * v.z, a.m[1][0] * v.x + a.m[1][1] * v.y + a.m[1][2] * v.z,
          a.m[2][0] * v.x + a.m[2][1] * v.y + a.m[2][2] * v.z};
}
inline Mat3 transpose(const Mat3& a) {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[j][i];
  return r;
}
inline Mat3 from_columns(const Vec3& c0, const Vec3& c1, const Vec3& c2) {
  Mat3 r;
  const Vec3 c[3] = {c0, c1, c2};
  for (int j = 0; j < 3; ++j) {
    r.m[0][j] = c[j].x;
    r.m[1][j] = c[j].y;
    r.m[2][j] = c[j].z;
  }
  return r;
}
inline Mat3 rot_x(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {{{1, 0, 0}, {0, c, -s}, {0, s, c}}};
}
inline Mat3 rot_y(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}};
}
inline Mat3 rot_z(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
}
// The joint-limit convention of joint_limits.h, R = Ry(y) Rz(z) Rx(x), angles in degrees.
inline Mat3 rot_yzx_deg(double y, double z, double x) {
  return rot_y(y * kDeg) * rot_z(z * kDeg) * rot_x(x * kDeg);
}
// The mirror image through the body's midplane (x -> -x): a left-side joint rotation becomes the right one.
inline Mat3 mirrored(Mat3 a) {
  a.m[0][1] = -a.m[0][1];
  a.m[0][2] = -a.m[0][2];
  a.m[1][0] = -a.m[1][0];
  a.m[2][0] = -a.m[2][0];
  return a;
}

// Easing of a progress s (clamped to [0, 1]) and modular arithmetic that stays right for negative beats.
inline double clamp01(double s) { return std::clamp(s, 0.0, 1.0); }
inline double ease(double s) { return 0.5 - 0.5 * std::cos(M_PI * clamp01(s)); }
inline double smoothstep(double s) {
  s = clamp01(s);
  return s * s * (3 - 2 * s);
}
inline double positive_mod(double a, double m) {
  const double r = std::fmod(a, m);
  return r < 0 ? r + m : r;
}
inline int floor_div(int a, int b) { return static_cast<int>(std::floor(static_cast<double>(a) / b)); }

}  // namespace troupe::synth::choreography
