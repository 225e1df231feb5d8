#pragma once
// The SMPL body mesh, for metrics that need the skin and not only the joints (TIF's mesh-mesh
// test, metrics.md §4.3). Troupe ships no SMPL model (its licence forbids it): the user passes
// the .npz they are licensed to use, in the layout smplx loads (`SMPL(model_path, ext='npz')`):
//
//   v_template    (V, 3)        rest-pose vertices, Y-up, metres
//   posedirs      (V, 3, P)     pose blend shapes, P = 9 * 23 = 207
//   J_regressor   (24, V)       dense; rest joints = J_regressor · v_template
//   weights       (V, 24)       skinning weights
//   f             (F, 3)        triangles, vertex indices
//   kintree_table (2, 24)       optional; its parents must be SMPL's
//
// Other keys (shapedirs, …) are ignored: the metrics use betas = 0, the mean body.
#include <torch/torch.h>

#include <string>

#include "motion/smpl_motion.h"

namespace troupe::motion {

struct SmplBody {
  std::string path;          // the file it was read from, for reports
  torch::Tensor v_template;  // (V, 3) float64
  torch::Tensor posedirs;    // (207, V * 3) float64: vertex offsets per pose feature
  torch::Tensor joints;      // (24, 3) float64 rest joints
  torch::Tensor weights;     // (V, 24) float64
  torch::Tensor faces;       // (F, 3) int64

  int64_t num_vertices() const { return v_template.size(0); }
};

// Throws Error naming `path` and the key: a missing file or key, a wrong shape (e.g. an SMPL-H or
// SMPL-X file with more joints), a sparse J_regressor saved as a Python object, non-finite values,
// face indices out of range, or a kintree_table that is not SMPL's.
SmplBody read_smpl_body(const std::string& path);

// Linear blend skinning with pose blend shapes (smplx's `lbs`, betas = 0): vertices (..., V, 3)
// for poses (..., 24, 3) axis-angle and root positions trans (..., 3). The body is placed as
// Troupe's skeleton places it (motion/skeleton.h): the pelvis joint at `trans`, in the motion's
// own frame (SMPL's rest mesh is Y-up; a Z-up global orientation turns it Z-up).
torch::Tensor skin(const SmplBody& body, const SmplMotion& motion);

}  // namespace troupe::motion
