#include "synth/dancer_body.h"

namespace troupe::synth::choreography {

const Body& body() {
  static const Body b = [] {
    Body r;
    const auto o = motion::smpl_skeleton().offsets.accessor<double, 2>();
    for (int j = 0; j < motion::kSmplJoints; ++j) r.offset[j] = {o[j][0], o[j][1], o[j][2]};
    return r;
  }();
  return b;
}

Leg leg(int foot) {
  const auto& b = body();
  return {b.offset[kHip[foot]], b.offset[kKnee[foot]], b.offset[kAnkle[foot]]};
}

LegRotations solve_leg(const Leg& leg, const Mat3& pelvis_rotation, const Vec3& pelvis, const Vec3& ankle_target,
                       const Mat3& foot_rotation, const Vec3& knee_direction) {
  const Vec3 hip = pelvis + pelvis_rotation * leg.hip;
  const Vec3 to_target = ankle_target - hip;
  const double knee = leg.knee_for_distance(norm(to_target));
  const Vec3 local_line = normalized(leg.hip_to_ankle(knee));
  // In the thigh's frame the bent knee points along +z; pick the frames' second axes from those directions.
  const Vec3 forward{0, 0, 1};
  const Vec3 e1 = local_line, e2 = normalized(forward - dot(forward, e1) * e1), e3 = cross(e1, e2);
  const Vec3 f1 = normalized(to_target), f2 = normalized(knee_direction - dot(knee_direction, f1) * f1),
             f3 = cross(f1, f2);
  const Mat3 thigh_world = from_columns(f1, f2, f3) * transpose(from_columns(e1, e2, e3));
  LegRotations r;
  r.hip = transpose(pelvis_rotation) * thigh_world;
  r.knee = rot_x(knee);
  r.ankle = transpose(thigh_world * r.knee) * foot_rotation;
  return r;
}

}  // namespace troupe::synth::choreography
