#include "motion/foot_lock.h"

#include <cmath>
#include <vector>

#include "core/error.h"
#include "motion/blocks.h"
#include "motion/rotations.h"
#include "motion/skeleton.h"

namespace troupe::motion {

namespace {

torch::Tensor unit(const torch::Tensor& v) { return v / v.norm(2, -1, true).clamp_min(1e-12); }
torch::Tensor dot_rows(const torch::Tensor& a, const torch::Tensor& b) { return (a * b).sum(-1); }
torch::Tensor rotate(const torch::Tensor& rotation, const torch::Tensor& v) {
  return torch::matmul(rotation, v.unsqueeze(-1)).squeeze(-1);
}

// The rotation (N, 3, 3) that turns unit vectors u into unit vectors v (N, 3) by the shortest arc.
torch::Tensor rotation_between(const torch::Tensor& u, const torch::Tensor& v) {
  const auto axis = torch::cross(u, v, -1);
  const auto sine = axis.norm(2, -1, true);
  const auto angle = torch::atan2(sine, dot_rows(u, v).unsqueeze(-1));
  return axis_angle_to_matrix(axis / sine.clamp_min(1e-12) * angle);
}

// One leg's joints and the columns of its two contacts in the (T, 4) contact channels.
struct Leg {
  int64_t hip, knee, ankle;
  int64_t ankle_contact, toe_contact;
};
constexpr Leg kLegs[2] = {{1, 4, 7, 0, 2}, {2, 5, 8, 1, 3}};

// A plant: contact frames first..last, the ankle held where it is on frame `first`.
struct Plant {
  int64_t first, last;
};

// The plants of one leg: each contact run, cut where holding the ankle where it was on the
// plant's first frame would leave it more than max_drift from the motion's own ankle on the
// floor, or out of the leg's reach; after a cut the foot takes step_frames to step on.
// ankle, hip (T, 3) world positions.
std::vector<Plant> plants_of(const torch::Tensor& planted, const torch::Tensor& ankle, const torch::Tensor& hip,
                             double leg_length, const FootLockOptions& options) {
  const auto is_planted = planted.accessor<bool, 1>();
  const auto a = ankle.accessor<double, 2>(), h = hip.accessor<double, 2>();
  const auto holds = [&](int64_t anchor, int64_t t) {
    const double dx = a[t][0] - a[anchor][0], dy = a[t][1] - a[anchor][1];
    double reach = 0;
    for (int k = 0; k < 3; ++k) reach += (a[anchor][k] - h[t][k]) * (a[anchor][k] - h[t][k]);
    return dx * dx + dy * dy <= options.max_drift * options.max_drift &&
           std::sqrt(reach) <= options.max_reach * leg_length;
  };
  std::vector<Plant> plants;
  const int64_t frames = planted.size(0);
  for (int64_t t = 0; t < frames;) {
    if (!is_planted[t]) {
      ++t;
      continue;
    }
    Plant p{t, t};
    while (p.last + 1 < frames && is_planted[p.last + 1] && holds(p.first, p.last + 1)) ++p.last;
    plants.push_back(p);
    t = p.last + 1;
    if (t < frames && is_planted[t]) t += options.step_frames;  // cut inside a contact run: step on
  }
  return plants;
}

// What locking does to one frame: the foot is moved by the offset (position and rotation)
// interpolated from frame `from`'s offset to frame `to`'s by `u`. A plant's frames carry their
// own offset (from = to = the frame); `no_offset` stands for the motion as it is.
struct Blend {
  std::vector<int64_t> frame, from, to;
  std::vector<double> u;
  void add(int64_t t, int64_t a, int64_t b, double weight) {
    frame.push_back(t);
    from.push_back(a);
    to.push_back(b);
    u.push_back(weight);
  }
};

// Between two plants closer than 2 blend_frames the foot goes straight from one offset to the
// next (a step); a longer gap eases out of the first plant and into the next over blend_frames
// each, and the motion's own foot moves in between.
Blend blend_schedule(const std::vector<Plant>& plants, int64_t frames, int64_t blend_frames, int64_t no_offset) {
  Blend b;
  const auto ease = [&](int64_t plant_edge, int64_t step) {  // step -1: before a plant, +1: after
    for (int64_t k = 1; k <= blend_frames; ++k) {
      const int64_t t = plant_edge + step * k;
      if (t < 0 || t >= frames) return;
      b.add(t, plant_edge, no_offset, static_cast<double>(k) / static_cast<double>(blend_frames + 1));
    }
  };
  for (size_t i = 0; i < plants.size(); ++i) {
    const Plant& p = plants[i];
    if (i == 0) ease(p.first, -1);
    for (int64_t t = p.first; t <= p.last; ++t) b.add(t, t, t, 0.0);
    if (i + 1 == plants.size()) {
      ease(p.last, +1);
      continue;
    }
    const Plant& next = plants[i + 1];
    const int64_t span = next.first - p.last;
    if (span - 1 <= 2 * blend_frames) {
      for (int64_t t = p.last + 1; t < next.first; ++t)
        b.add(t, p.last, next.first, static_cast<double>(t - p.last) / static_cast<double>(span));
    } else {
      ease(p.last, +1);
      ease(next.first, -1);
    }
  }
  return b;
}

// Plants one leg of one dancer: writes the changed hip, knee and ankle rotations into `poses`
// (T, 24, 3) axis-angle.
void lock_leg(torch::Tensor& poses, const WorldTransforms& world, const Leg& leg, const torch::Tensor& contacts,
              const FootLockOptions& options) {
  const auto contact = (contacts.select(-1, leg.ankle_contact) > 0.5) | (contacts.select(-1, leg.toe_contact) > 0.5);
  const auto ankle_all = world.positions.select(-2, leg.ankle);  // (T, 3)
  const auto hip_all = world.positions.select(-2, leg.hip);
  const auto& bones = smpl_skeleton().offsets;
  const double leg_length = (bones[leg.knee].norm() + bones[leg.ankle].norm()).item<double>();
  const std::vector<Plant> plants = plants_of(plant_frames(contact, options), ankle_all, hip_all, leg_length, options);
  if (plants.empty()) return;
  const int64_t frames = contact.size(0);
  const auto foot_all = matrix_to_quaternion(world.rotations.select(-3, leg.ankle));  // (T, 4)

  // Each plant frame's offset: from its own ankle to the plant's first, and its foot's rotation
  // onto the first's; row T is no offset.
  auto shift = torch::zeros({frames + 1, 3}, torch::kFloat64);
  auto turn = torch::zeros({frames + 1, 4}, torch::kFloat64);
  turn.select(-1, 0).fill_(1.0);
  for (const Plant& p : plants) {
    const auto span = torch::indexing::Slice(p.first, p.last + 1);
    shift.index_put_({span}, ankle_all[p.first] - ankle_all.index({span}));
    turn.index_put_({span}, quaternion_multiply(foot_all[p.first].expand({p.last - p.first + 1, 4}),
                                                quaternion_conjugate(foot_all.index({span}))));
  }
  const Blend blend = blend_schedule(plants, frames, options.blend_frames, frames);
  const auto at = torch::tensor(blend.frame), from = torch::tensor(blend.from), to = torch::tensor(blend.to);
  const auto u = torch::tensor(blend.u, torch::kFloat64);
  const auto ankle = ankle_all.index({at});
  const auto target = ankle + torch::lerp(shift.index({from}), shift.index({to}), u.unsqueeze(-1));
  const auto foot = quaternion_to_matrix(
      quaternion_multiply(quaternion_slerp(turn.index({from}), turn.index({to}), u), foot_all.index({at})));
  const auto position = [&](int64_t joint) { return world.positions.index({at, joint}); };
  const auto rotation = [&](int64_t joint) { return world.rotations.index({at, joint}); };
  const LegRotations ik =
      two_bone_ik(position(leg.hip), position(leg.knee), ankle, rotation(leg.hip), rotation(leg.knee), target);
  const auto to_local = [](const torch::Tensor& parent_world, const torch::Tensor& child_world) {
    return matrix_to_axis_angle(torch::matmul(parent_world.transpose(-1, -2), child_world));
  };
  poses.index_put_({at, leg.hip}, to_local(rotation(0), ik.hip_world));
  poses.index_put_({at, leg.knee}, to_local(ik.hip_world, ik.knee_world));
  poses.index_put_({at, leg.ankle}, to_local(ik.knee_world, foot));
}

}  // namespace

torch::Tensor plant_frames(const torch::Tensor& contact, const FootLockOptions& options) {
  auto planted = contact.to(torch::kBool).clone();
  auto a = planted.accessor<bool, 1>();
  const int64_t frames = planted.size(0);
  for (int64_t begin = 0; begin < frames;) {
    int64_t end = begin;
    while (end < frames && a[end] == a[begin]) ++end;
    if (a[begin] && end - begin < options.min_contact_frames) {
      for (int64_t t = begin; t < end; ++t) a[t] = false;
    }
    begin = end;
  }
  return planted;
}

LegRotations two_bone_ik(const torch::Tensor& hip, const torch::Tensor& knee, const torch::Tensor& ankle,
                         const torch::Tensor& hip_world, const torch::Tensor& knee_world, const torch::Tensor& target) {
  constexpr double kSlack = 1e-6;  // metres kept from the fully folded and fully straight leg
  const auto thigh = (knee - hip).norm(2, -1), shin = (ankle - knee).norm(2, -1);
  const auto reach = torch::maximum(torch::minimum((target - hip).norm(2, -1), thigh + shin - kSlack),
                                    (thigh - shin).abs() + kSlack);
  // 1. Bend the knee until the ankle lies at `reach` from the hip (law of cosines at the knee).
  const auto knee_angle = torch::acos(dot_rows(unit(hip - knee), unit(ankle - knee)).clamp(-1, 1));
  const auto wanted_angle =
      torch::acos(((thigh.square() + shin.square() - reach.square()) / (2 * thigh * shin)).clamp(-1, 1));
  auto axis = torch::cross(hip - knee, ankle - knee, -1);
  // A straight leg spans no plane: bend it the way a knee bends, about the knee's own -x (SMPL).
  const auto knee_bend_axis = rotate(knee_world, torch::tensor({-1.0, 0.0, 0.0}, hip.options()));
  axis = torch::where(axis.norm(2, -1, true) > 1e-9, axis, knee_bend_axis);
  const auto bend = axis_angle_to_matrix(unit(axis) * (wanted_angle - knee_angle).unsqueeze(-1));
  const auto bent_ankle = knee + rotate(bend, ankle - knee);
  // 2. Swing the whole leg about the hip so that the ankle points at the target.
  const auto swing = rotation_between(unit(bent_ankle - hip), unit(target - hip));
  return {torch::matmul(swing, hip_world), torch::matmul(swing, torch::matmul(bend, knee_world))};
}

torch::Tensor lock_feet(const torch::Tensor& poses, const torch::Tensor& trans, const torch::Tensor& contacts,
                        const FootLockOptions& options) {
  if (poses.dim() != 4 || poses.size(2) != kSmplJoints || poses.size(3) != 3)
    throw Error("foot locking: expected poses (C, T, 24, 3)");
  if (trans.sizes() != torch::IntArrayRef({poses.size(0), poses.size(1), 3}) ||
      contacts.sizes() != torch::IntArrayRef({poses.size(0), poses.size(1), 4}))
    throw Error("foot locking: trans (C, T, 3) and contacts (C, T, 4) must match poses (C, T, 24, 3)");
  auto locked = poses.to(torch::kFloat64).clone();
  const auto root = trans.to(torch::kFloat64);
  const auto contact = contacts.to(torch::kFloat64);
  for (int64_t d = 0; d < poses.size(0); ++d) {
    auto dancer = locked[d];
    const auto rotations = in_frame_blocks(dancer.size(0), [&](int64_t begin, int64_t count) {
      return axis_angle_to_matrix(dancer.narrow(0, begin, count));
    });
    const WorldTransforms world = world_transforms(smpl_skeleton(), rotations, root[d]);
    for (const Leg& leg : kLegs) lock_leg(dancer, world, leg, contact[d], options);
  }
  return locked;
}

}  // namespace troupe::motion
