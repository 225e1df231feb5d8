#pragma once
// TIF with the SMPL mesh, metrics.md §4.3's exact definition: per frame, skin every dancer
// (motion/smpl_body.h, betas = 0) and count the dancer pairs whose meshes intersect (some triangle
// of one crosses some triangle of the other). FCL does the mesh-mesh test: a bounding-box tree
// over each dancer's triangles, refitted to every frame's vertices, then exact triangle-triangle
// tests. A body entirely inside another without a crossing triangle does not count; with real
// bodies that cannot happen without crossings first.
#include <torch/torch.h>

#include "motion/smpl_body.h"
#include "motion/smpl_motion.h"

namespace troupe::eval {

// group: poses (C, T, 24, 3) axis-angle and trans (C, T, 3), any up axis -> (T) int64 colliding
// unordered pairs per frame. Pairs whose vertex boxes do not overlap skip the mesh test.
torch::Tensor mesh_colliding_pairs_per_frame(const motion::SmplBody& body, const motion::SmplMotion& group);

}  // namespace troupe::eval
