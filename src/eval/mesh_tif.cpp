#include "eval/mesh_tif.h"

// Debian's libfcl was compiled without C++17's aligned new, so Eigen gave its BVH nodes Eigen's
// own operator new[] (malloc underneath) there. Eigen must decide the same here: libfcl's inline
// destructors are instantiated in this file, and would otherwise free with the global delete[]
// what libfcl allocated (AddressSanitizer: alloc-dealloc-mismatch in the sanitizer suite).
#define EIGEN_HAS_CXX17_OVERALIGN 0
#include <fcl/fcl.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "core/error.h"

namespace troupe::eval {
namespace {

using Mesh = fcl::BVHModel<fcl::AABBd>;

// Frames skinned in one call: the pose blend shapes are one matrix product per call, and packing
// their (207, 3V) matrix costs as much as multiplying a few frames by it.
constexpr int64_t kFramesPerSkinning = 16;

std::vector<fcl::Triangle> triangles_of(const motion::SmplBody& body) {
  const auto faces = body.faces.contiguous();
  const auto* f = faces.data_ptr<int64_t>();
  std::vector<fcl::Triangle> triangles;
  for (int64_t i = 0; i < faces.size(0); ++i) triangles.emplace_back(f[3 * i], f[3 * i + 1], f[3 * i + 2]);
  return triangles;
}

std::vector<fcl::Vector3d> points_of(const torch::Tensor& vertices) {  // (V, 3) float64
  const auto v = vertices.contiguous();
  const auto* p = v.data_ptr<double>();
  std::vector<fcl::Vector3d> points;
  points.reserve(v.size(0));
  for (int64_t i = 0; i < v.size(0); ++i) points.emplace_back(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
  return points;
}

// One dancer's mesh for collision queries. The tree is built on first use and refitted after:
// refitting keeps the triangle grouping and only recomputes boxes, ~20x cheaper than a rebuild.
class DancerMesh {
 public:
  explicit DancerMesh(const std::vector<fcl::Triangle>& triangles) : triangles_(triangles) {}

  const fcl::CollisionObjectd& at(const torch::Tensor& vertices, int64_t frame) {
    if (frame == frame_) return *object_;
    const auto points = points_of(vertices);
    if (!object_) {
      mesh_ = std::make_shared<Mesh>();
      mesh_->beginModel();
      mesh_->addSubModel(points, triangles_);
      mesh_->endModel();
      object_ = std::make_unique<fcl::CollisionObjectd>(mesh_);
    } else {
      mesh_->beginUpdateModel();
      mesh_->updateSubModel(points);
      mesh_->endUpdateModel(/*refit=*/true, /*bottomup=*/true);
      object_->computeAABB();
    }
    frame_ = frame;
    return *object_;
  }

 private:
  const std::vector<fcl::Triangle>& triangles_;
  std::shared_ptr<Mesh> mesh_;
  std::unique_ptr<fcl::CollisionObjectd> object_;
  int64_t frame_ = -1;
};

bool meshes_intersect(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
  fcl::CollisionRequestd request;  // stops at the first intersecting triangle pair
  fcl::CollisionResultd result;
  return fcl::collide(&a, &b, request, result) > 0;
}

void check_group(const motion::SmplMotion& group) {
  const auto& p = group.poses;
  const auto& t = group.trans;
  if (!p.defined() || p.dim() != 4 || p.size(2) != 24 || p.size(3) != 3 || !t.defined() || t.dim() != 3 ||
      t.size(0) != p.size(0) || t.size(1) != p.size(1) || t.size(2) != 3)
    throw Error("mesh TIF: expected poses (C, T, 24, 3) and trans (C, T, 3)");
}

}  // namespace

torch::Tensor mesh_colliding_pairs_per_frame(const motion::SmplBody& body, const motion::SmplMotion& group) {
  check_group(group);
  const int64_t C = group.poses.size(0), T = group.poses.size(1);
  std::vector<int64_t> counts(T, 0);
  if (C < 2) return torch::tensor(counts);
  const auto triangles = triangles_of(body);
  std::vector<DancerMesh> meshes;
  meshes.reserve(C);
  for (int64_t c = 0; c < C; ++c) meshes.emplace_back(triangles);
  for (int64_t first = 0; first < T; first += kFramesPerSkinning) {
    const int64_t frames = std::min(kFramesPerSkinning, T - first);
    const auto vertices = motion::skin(body, {group.poses.narrow(1, first, frames), group.trans.narrow(1, first, frames)});
    const auto lo = std::get<0>(vertices.min(2)), hi = std::get<0>(vertices.max(2));  // (C, frames, 3)
    // (C, C, frames): whether the dancers' vertex boxes overlap.
    const auto boxes_overlap = ((lo.unsqueeze(1) <= hi.unsqueeze(0)) & (lo.unsqueeze(0) <= hi.unsqueeze(1))).all(-1);
    const auto overlap = boxes_overlap.accessor<bool, 3>();
    for (int64_t k = 0; k < frames; ++k) {
      const int64_t f = first + k;
      for (int64_t i = 0; i < C; ++i)
        for (int64_t j = i + 1; j < C; ++j)
          if (overlap[i][j][k] && meshes_intersect(meshes[i].at(vertices[i][k], f), meshes[j].at(vertices[j][k], f)))
            ++counts[f];
    }
  }
  return torch::tensor(counts);
}

}  // namespace troupe::eval
