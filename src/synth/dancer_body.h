#pragma once
// The dancer's body as the choreography poses it: SMPL's rest offsets as Vec3, the leg joints, and
// analytic two-bone IK that puts a planted ankle exactly on its footprint. Everything is in SMPL's
// native Y-up frame (+x the body's left, +y up, +z forward), where the rest offsets live.
#include "motion/skeleton.h"
#include "synth/small_algebra.h"

namespace troupe::synth::choreography {

// Body sides, indexing the feet and the arms.
constexpr int kLeft = 0;
constexpr int kRight = 1;

// The skeleton's rest offsets as Vec3.
struct Body {
  Vec3 offset[motion::kSmplJoints];
};
const Body& body();

// SMPL joint indices of each side's hip, knee, ankle and toe, indexed by kLeft and kRight.
constexpr int kHip[2] = {1, 2};
constexpr int kKnee[2] = {4, 5};
constexpr int kAnkle[2] = {7, 8};
constexpr int kToe[2] = {10, 11};
// +1 for the left foot (the body's +x), -1 for the right.
inline double side_sign(int foot) { return foot == kLeft ? 1.0 : -1.0; }

// The knee flexion range, radians, that the IK keeps to.
constexpr double kMinKneeFlexion = 3 * kDeg;
constexpr double kMaxKneeFlexion = 140 * kDeg;

// A leg as two bones: the knee is a hinge about the thigh's x axis.
struct Leg {
  Vec3 hip, thigh, shin;  // pelvis->hip, hip->knee, knee->ankle rest offsets
  Vec3 hip_to_ankle(double knee) const { return thigh + rot_x(knee) * shin; }
  // The knee flexion that puts the ankle `distance` from the hip. |thigh + Rx(k) shin|^2 =
  // |thigh|^2 + |shin|^2 + 2 (C + A cos k + B sin k); the length is largest a few degrees short of
  // straight (the rest bones are not collinear) and falls monotonically with flexion beyond it.
  double knee_for_distance(double distance) const {
    const double A = thigh.y * shin.y + thigh.z * shin.z;
    const double B = thigh.z * shin.y - thigh.y * shin.z;
    const double C = thigh.x * shin.x;
    const double K = 0.5 * (distance * distance - dot(thigh, thigh) - dot(shin, shin)) - C;
    const double R = std::hypot(A, B);
    const double knee = std::atan2(B, A) + std::acos(std::clamp(K / R, -1.0, 1.0));
    return std::clamp(knee, kMinKneeFlexion, kMaxKneeFlexion);
  }
  double reach() const { return norm(hip_to_ankle(kMinKneeFlexion)); }
};

// The rest bones of the left (kLeft) or right (kRight) leg.
Leg leg(int foot);

struct LegRotations {
  Mat3 hip, knee, ankle;  // local
};

// Analytic two-bone IK: the knee flexion comes from the hip-ankle distance, the thigh is turned so the
// hip->ankle line hits the target with the knee pointing along `knee_direction` (the foot's heading), and
// the ankle takes whatever rotation gives the foot its world rotation.
LegRotations solve_leg(const Leg& leg, const Mat3& pelvis_rotation, const Vec3& pelvis, const Vec3& ankle_target,
                       const Mat3& foot_rotation, const Vec3& knee_direction);

}  // namespace troupe::synth::choreography
