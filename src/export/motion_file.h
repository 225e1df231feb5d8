#pragma once
// motion.npz, the group motion file `troupe generate` writes and `troupe export` reads. This is
// the one place its format is defined:
//
//   poses     (C, T, 72)     float32  SMPL axis-angle per joint; joint 0 is the global orientation
//   trans     (C, T, 3)      float32  root (pelvis) position, metres
//   joints    (C, T, 24, 3)  float32  joint positions from forward kinematics, metres
//   contacts  (C, T, 4)      float32  0/1 foot contacts of joints 7, 8, 10, 11
//   fps       ()             float64  frames per second
//   up        ()             '<U1'    "z": Troupe's frame, floor in x-y
//
// Every dancer has its own leading index: dancers are never interleaved along one axis.
#include <torch/torch.h>

#include <string>

#include "motion/smpl_motion.h"

namespace troupe::exporting {

struct GroupMotion {
  motion::SmplMotion smpl;  // poses (C, T, 24, 3), trans (C, T, 3), float64, Z-up
  torch::Tensor joints;     // (C, T, 24, 3) float64, Z-up
  torch::Tensor contacts;   // (C, T, 4) float64
  double fps = 30.0;

  int64_t dancers() const { return smpl.poses.size(0); }
  int64_t frames() const { return smpl.poses.size(1); }
};

// Joints by forward kinematics and foot contacts for Z-up SMPL motion (C, T, 24, 3).
GroupMotion group_motion_from_smpl(const motion::SmplMotion& zup, double fps);

// Throws Error naming `path` and the key for a missing key, a shape that disagrees with the
// table above, a non-finite value, an fps outside 1 to 1000 (core/input.h), an up axis other
// than "z", more array data than read_npz allows or memory running out.
GroupMotion read_group_motion(const std::string& path);
// Writes atomically; checks `motion` as read_group_motion does, naming `path`.
void write_group_motion(const std::string& path, const GroupMotion& motion);

// A motion file of either kind `troupe export` accepts: a motion.npz, or a dataset sequence
// (AIOZ-GDance motions_smpl/<seq>.pkl, 30 fps) read through data/aioz.h.
GroupMotion read_motion_input(const std::string& path);

}  // namespace troupe::exporting
