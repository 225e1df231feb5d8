#include "motion/foot_lock.h"

#include "core/error.h"
#include "motion/rotations.h"
#include "motion/skeleton.h"
#include "test_util.h"

namespace troupe::motion {
namespace {
using testing::expect_close;
using torch::indexing::Slice;

constexpr int64_t kLeftHip = 1, kLeftKnee = 4, kLeftAnkle = 7, kLeftToe = 10;

// Local rotations (N, 24, 3, 3) of random poses with bent legs, and their world transforms.
struct Posed {
  torch::Tensor local;
  WorldTransforms world;
};

Posed random_legs(int64_t n) {
  auto poses = torch::randn({n, 24, 3}, torch::kFloat64) * 0.3;
  poses.index_put_({Slice(), kLeftKnee, 0}, torch::rand({n}, torch::kFloat64) * 1.5 + 0.1);  // a bent knee
  const auto local = axis_angle_to_matrix(poses);
  return {local, world_transforms(smpl_skeleton(), local, torch::randn({n, 3}, torch::kFloat64))};
}

// The left ankle after replacing hip and knee world rotations: FK of the new local rotations.
torch::Tensor ankle_after(const Posed& p, const LegRotations& ik) {
  auto local = p.local.clone();
  const auto pelvis = p.world.rotations.select(-3, 0);
  local.index_put_({Slice(), kLeftHip}, torch::matmul(pelvis.transpose(-1, -2), ik.hip_world));
  local.index_put_({Slice(), kLeftKnee}, torch::matmul(ik.hip_world.transpose(-1, -2), ik.knee_world));
  return forward_kinematics(smpl_skeleton(), local, p.world.positions.select(-2, 0)).select(-2, kLeftAnkle);
}

torch::Tensor joint(const WorldTransforms& w, int64_t j) { return w.positions.select(-2, j); }
torch::Tensor joint_rotation(const WorldTransforms& w, int64_t j) { return w.rotations.select(-3, j); }

LegRotations solve(const Posed& p, const torch::Tensor& target) {
  return two_bone_ik(joint(p.world, kLeftHip), joint(p.world, kLeftKnee), joint(p.world, kLeftAnkle),
                     joint_rotation(p.world, kLeftHip), joint_rotation(p.world, kLeftKnee), target);
}

TEST(TwoBoneIk, PutsTheAnkleOnEveryReachableTarget) {
  torch::manual_seed(5);
  const Posed p = random_legs(64);
  // Targets: the ankle of another random pose of the same leg, hung from this hip.
  const Posed other = random_legs(64);
  const auto target = joint(p.world, kLeftHip) + joint(other.world, kLeftAnkle) - joint(other.world, kLeftHip);
  expect_close(ankle_after(p, solve(p, target)), target, 1e-9, "ankle");
}

TEST(TwoBoneIk, StretchesTheLegStraightTowardAnUnreachableTarget) {
  torch::manual_seed(6);
  const Posed p = random_legs(16);
  const auto hip = joint(p.world, kLeftHip);
  const double leg = ((joint(p.world, kLeftKnee) - hip).norm(2, -1) + (joint(p.world, kLeftAnkle) - joint(p.world, kLeftKnee)).norm(2, -1))[0].item<double>();
  const auto direction = torch::nn::functional::normalize(torch::randn({16, 3}, torch::kFloat64),
                                                          torch::nn::functional::NormalizeFuncOptions().dim(-1));
  const auto ankle = ankle_after(p, solve(p, hip + 3 * leg * direction));
  expect_close(ankle, hip + leg * direction, 1e-5, "ankle at full reach on the line to the target");
}

TEST(TwoBoneIk, LeavesAnAnkleThatIsAlreadyThere) {
  torch::manual_seed(7);
  const Posed p = random_legs(8);
  const LegRotations ik = solve(p, joint(p.world, kLeftAnkle));
  expect_close(ik.hip_world, joint_rotation(p.world, kLeftHip), 1e-9, "hip");
  expect_close(ik.knee_world, joint_rotation(p.world, kLeftKnee), 1e-9, "knee");
}

TEST(PlantFrames, DropsContactRunsShorterThanTheMinimum) {
  const auto contact = torch::tensor({1, 1, 0, 1, 0, 0, 1, 1, 1, 0}, torch::kInt64).to(torch::kBool);
  FootLockOptions options;
  options.min_contact_frames = 3;
  const auto planted = plant_frames(contact, options).to(torch::kInt64);
  EXPECT_TRUE(planted.equal(torch::tensor({0, 0, 0, 0, 0, 0, 1, 1, 1, 0}, torch::kInt64)));
}

// One dancer standing with slightly bent knees while the root slides 1 cm a frame along x:
// the whole body, feet included, glides over the floor.
struct Glide {
  torch::Tensor poses, trans, contacts;
};

Glide gliding_dancer(int64_t frames) {
  auto poses = torch::zeros({1, frames, 24, 3}, torch::kFloat64);
  poses.index_put_({Slice(), Slice(), kLeftKnee, 0}, 0.3);
  poses.index_put_({Slice(), Slice(), 5, 0}, 0.3);
  auto trans = torch::zeros({1, frames, 3}, torch::kFloat64);
  trans.index_put_({0, Slice(), 0}, torch::arange(frames, torch::kFloat64) * 0.01);
  return {poses, trans, torch::zeros({1, frames, 4}, torch::kFloat64)};
}

torch::Tensor joints_of(const torch::Tensor& poses, const torch::Tensor& trans) {
  return forward_kinematics_axis_angle(smpl_skeleton(), poses, trans);
}

TEST(LockFeet, HoldsAPlantedFootStillAndLeavesEverythingElse) {
  Glide g = gliding_dancer(40);
  g.contacts.index_put_({0, Slice(10, 21), 0}, 1.0);  // left ankle on the floor, frames 10-20
  FootLockOptions options;
  options.blend_frames = 4;
  const auto locked = lock_feet(g.poses, g.trans, g.contacts, options);
  const auto joints = joints_of(locked, g.trans)[0];
  for (const int64_t foot : {kLeftAnkle, kLeftToe}) {
    const auto planted = joints.index({Slice(10, 21), foot});
    expect_close(planted, planted[0].expand_as(planted), 1e-9, "a planted foot joint");
  }
  // The plant holds its first frame's ankle: the glide's own position there.
  expect_close(joints[10][kLeftAnkle], joints_of(g.poses, g.trans)[0][10][kLeftAnkle], 1e-9, "the held position");
  // Beyond the blend, and the right leg and the upper body everywhere, are untouched bit for bit.
  EXPECT_TRUE(locked.index({0, Slice(0, 6)}).equal(g.poses.index({0, Slice(0, 6)})));
  EXPECT_TRUE(locked.index({0, Slice(25)}).equal(g.poses.index({0, Slice(25)})));
  for (const int64_t j : {0, 2, 3, 5, 8, 11, 12, 15, 20})
    EXPECT_TRUE(locked.index({0, Slice(), j}).equal(g.poses.index({0, Slice(), j}))) << "joint " << j;
}

TEST(LockFeet, EasesInAndOutWithoutAJump) {
  Glide g = gliding_dancer(40);
  g.contacts.index_put_({0, Slice(10, 21), 2}, 1.0);  // the toe's contact plants the leg too
  const auto joints = joints_of(lock_feet(g.poses, g.trans, g.contacts), g.trans)[0];
  const auto ankle = joints.index({Slice(), kLeftAnkle});
  const double largest_step = torch::diff(ankle, 1, 0).norm(2, -1).max().item<double>();
  // Leaving the plant (held at frame 10's ankle), the ankle must catch up with the glide, 10 cm
  // ahead at frame 20 and moving on at 1 cm a frame: eased over the blend's 4 frames it takes
  // five steps of 3 cm; without the blend it would jump 11 cm at once.
  EXPECT_NEAR(largest_step, 0.03, 1e-6);
}

TEST(LockFeet, StepsFromOnePlantToTheNextAcrossAShortGap) {
  Glide g = gliding_dancer(40);
  g.contacts.index_put_({0, Slice(5, 15), 0}, 1.0);   // plant held at frame 5's ankle
  g.contacts.index_put_({0, Slice(18, 30), 0}, 1.0);  // plant held at frame 18's: 13 cm on
  const auto joints = joints_of(lock_feet(g.poses, g.trans, g.contacts), g.trans)[0];
  const auto ankle = joints.index({Slice(), kLeftAnkle});
  const auto original = joints_of(g.poses, g.trans)[0].index({Slice(), kLeftAnkle});
  expect_close(ankle[14], original[5], 1e-9, "the first plant");
  expect_close(ankle[18], original[18], 1e-9, "the second plant");
  // Over the 3 gap frames (15-17) the foot covers the 13 cm in equal parts, 3.25 cm a frame.
  const auto steps = torch::diff(ankle.index({Slice(14, 19)}), 1, 0).norm(2, -1);
  expect_close(steps, torch::full({4}, 0.0325, torch::kFloat64), 1e-6, "steps across the gap");
}

TEST(LockFeet, CutsALongContactWhereTheFootWouldFallBehind) {
  Glide g = gliding_dancer(40);
  g.contacts.index_put_({0, Slice(), 0}, 1.0);  // "in contact" all along while the body glides away
  FootLockOptions options;
  options.max_drift = 0.155;  // clear of the glide's whole centimetres
  options.step_frames = 3;
  const auto joints = joints_of(lock_feet(g.poses, g.trans, g.contacts, options), g.trans)[0];
  const auto ankle = joints.index({Slice(), kLeftAnkle});
  // Held at frame 0 until it would lie more than 15.5 cm behind (frame 16), it steps on over 3
  // frames and plants again at frame 19 for another 15 cm.
  for (const auto& [first, last] : {std::pair<int64_t, int64_t>{0, 15}, {19, 34}}) {
    const auto planted = ankle.index({Slice(first, last + 1)});
    expect_close(planted, planted[0].expand_as(planted), 1e-9, "a plant");
  }
  const auto steps = torch::diff(ankle.index({Slice(15, 20)}), 1, 0).norm(2, -1);
  expect_close(steps, torch::full({4}, 0.0475, torch::kFloat64), 1e-6, "the step: 19 cm in 4 frames");
}

TEST(LockFeet, WithoutContactsChangesNothing) {
  const Glide g = gliding_dancer(12);
  EXPECT_TRUE(lock_feet(g.poses, g.trans, g.contacts).equal(g.poses));
}

TEST(LockFeet, RefusesMismatchedShapes) {
  const Glide g = gliding_dancer(12);
  EXPECT_THROW(lock_feet(g.poses, g.trans.narrow(1, 0, 5), g.contacts), Error);
  EXPECT_THROW(lock_feet(g.poses[0], g.trans, g.contacts), Error);
}

}  // namespace
}  // namespace troupe::motion
