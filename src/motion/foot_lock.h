#pragma once
// Foot locking: a post-process that plants each foot where the motion says it touches the floor.
//
// A diffusion model predicts foot contacts (the 151-d vector's first four channels) more
// reliably than it keeps a planted foot still, so its feet slide. For every leg, each run of
// contact frames (ankle or toe) becomes plants: the ankle is held at its position on the
// plant's first frame and the foot (ankle joint) at that frame's world orientation, so the toe
// stays too; a plant the body moves away from (options below) ends, and the foot steps on to
// the next. Two-bone inverse kinematics on hip and knee puts the ankle there. Off the plants
// the foot keeps its own motion plus an offset that changes smoothly: between two plants less
// than 2 blend_frames apart it goes from the first plant's offset to the next one's (a step),
// else it eases out of a plant and into the next over blend_frames each, so no frame jumps.
// Frames farther than that from every plant, the root path and every joint above the hips are
// left exactly as they were.
#include <torch/torch.h>

#include <cstdint>

namespace troupe::motion {

struct FootLockOptions {
  int64_t min_contact_frames = 3;  // shorter contact runs are flicker, not steps
  int64_t blend_frames = 4;        // frames to ease into and out of a plant (0.13 s at 30 fps)
  // A plant ends where the held ankle would be more than max_drift (metres, on the floor) from
  // the motion's own, or farther from the hip than max_reach of the leg's length; the foot
  // then steps on over step_frames and plants again.
  // 0.3 m and 5 frames: on real songs, where the DBN's paths move more than Troupe-Synth's,
  // 0.15 m and 3 frames left the planted feet at ~0.12-0.2 m/s, these at <= 0.08 m/s, with the
  // held-out Troupe-Synth scores unchanged (docs/quality.md).
  double max_drift = 0.3;
  double max_reach = 1.0;
  int64_t step_frames = 5;
};

// Contact runs of one foot (T,) bool, cleaned for locking: runs shorter than
// min_contact_frames dropped. Returns (T,) bool.
torch::Tensor plant_frames(const torch::Tensor& contact, const FootLockOptions& options);

// Rotates hip and knee so that the ankle reaches each target where it can, else the nearest
// point the straight leg reaches. hip, knee, ankle (N, 3) world positions of one leg, hip_world
// and knee_world (N, 3, 3) world rotations, target (N, 3). Returns the new world rotations of
// hip and knee, (N, 3, 3) each; the parents above the hip are unchanged.
struct LegRotations {
  torch::Tensor hip_world, knee_world;
};
LegRotations two_bone_ik(const torch::Tensor& hip, const torch::Tensor& knee, const torch::Tensor& ankle,
                         const torch::Tensor& hip_world, const torch::Tensor& knee_world, const torch::Tensor& target);

// SMPL motion with planted feet. poses (C, T, 24, 3) axis-angle, trans (C, T, 3) metres,
// contacts (C, T, 4) 0/1 for joints 7, 8, 10, 11 (the 151-d vector's order), any up axis.
// Returns the new poses (C, T, 24, 3), float64; only hips, knees and ankles change.
torch::Tensor lock_feet(const torch::Tensor& poses, const torch::Tensor& trans, const torch::Tensor& contacts,
                        const FootLockOptions& options = {});

}  // namespace troupe::motion
