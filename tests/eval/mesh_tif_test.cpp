#include "eval/mesh_tif.h"

#include <gtest/gtest.h>

#include <cmath>

#include "bodies.h"
#include "common/box_body.h"
#include "core/error.h"
#include "motion/up_axis.h"

namespace troupe::eval {
namespace {

// Two cubes of half-size h, B at distance d along x and turned 45° about z: B's nearest corner is
// h·√2 from its centre, so the meshes cross exactly when d < h + h·√2.
TEST(MeshTif, CubesCollideExactlyWhenTheirSurfacesCross) {
  const double h = 0.1;
  const auto body = troupe::testing::cube_body(h);
  const auto distances = torch::arange(0.05, 0.45, 0.01, torch::kFloat64);
  const int64_t T = distances.size(0);
  auto poses = torch::zeros({2, T, 24, 3}, torch::kFloat64);
  poses.select(0, 1).select(1, 0).select(1, 2).fill_(M_PI / 4);
  auto trans = torch::zeros({2, T, 3}, torch::kFloat64);
  trans.select(0, 1).select(1, 0).copy_(distances);
  const auto counts = mesh_colliding_pairs_per_frame(body, {poses, trans});
  for (int64_t f = 0; f < T; ++f) {
    const double d = distances[f].item<double>();
    EXPECT_EQ(counts[f].item<int64_t>(), d < h * (1 + std::sqrt(2.0)) ? 1 : 0) << "d = " << d;
  }
}

// Stood-up SMPL poses (the Z-up global orientation pre-multiplied) at roots (C, T, 3).
motion::SmplMotion stood_up(const torch::Tensor& poses, const torch::Tensor& roots) {
  return {motion::yup_to_zup({poses, torch::zeros_like(roots)}).poses, roots};
}

TEST(MeshTif, DancersWalkingThroughEachOtherCollideOnlyWhileCrossing) {
  // Bone boxes of half-width w in the same pose, B = A shifted by δ(t) = 3 - 0.2 t along y: they
  // must cross while |δ| < 2w and cannot while |δ| exceeds the body's extent along y.
  constexpr int64_t T = 31;
  const double w = 0.06;
  const auto body = troupe::testing::bone_box_body(w);
  const auto pose = testing::arms_down_pose(T);
  const auto t = torch::arange(T, torch::kFloat64);
  auto roots = torch::zeros({2, T, 3}, torch::kFloat64);
  roots[0].select(1, 1) = 1.5 - 0.1 * t;
  roots[1].select(1, 1) = -1.5 + 0.1 * t;
  roots.select(2, 2).fill_(0.95);
  const auto group = stood_up(torch::stack({pose, pose}), roots);
  const auto counts = mesh_colliding_pairs_per_frame(body, group);
  const auto vertices = motion::skin(body, {group.poses[0], group.trans[0]});  // (T, V, 3)
  const auto y = vertices.select(2, 1);
  const auto extent = std::get<0>(y.max(1)) - std::get<0>(y.min(1));
  int must = 0;
  for (int64_t f = 0; f < T; ++f) {
    const double delta = std::abs(3.0 - 0.2 * f);
    if (delta < 2 * w) {
      EXPECT_EQ(counts[f].item<int64_t>(), 1) << "frame " << f;
      ++must;
    }
    if (delta > extent[f].item<double>()) {
      EXPECT_EQ(counts[f].item<int64_t>(), 0) << "frame " << f;
    }
  }
  EXPECT_GE(must, 1);
  EXPECT_GE(counts.sum().item<int64_t>(), 3);
}

TEST(MeshTif, DancersOneMetreApartNeverCollide) {
  constexpr int64_t T = 60;
  const auto body = troupe::testing::bone_box_body(0.06);
  const auto poses = testing::arms_down_pose(T).unsqueeze(0).expand({4, T, 24, 3}).contiguous();
  const auto roots = testing::standing_roots(4, T, 1.0, 5);
  const auto counts = mesh_colliding_pairs_per_frame(body, stood_up(poses, roots));
  EXPECT_EQ(counts.sum().item<int64_t>(), 0);
}

TEST(MeshTif, RefusesMismatchedShapes) {
  const auto body = troupe::testing::cube_body(0.1);
  EXPECT_THROW(mesh_colliding_pairs_per_frame(body, {torch::zeros({2, 5, 24, 3}), torch::zeros({2, 4, 3})}), Error);
  EXPECT_THROW(mesh_colliding_pairs_per_frame(body, {torch::zeros({2, 5, 22, 3}), torch::zeros({2, 5, 3})}), Error);
}

}  // namespace
}  // namespace troupe::eval
