#pragma once
// SMPL parameter files, one per dancer, in the layouts other tools read:
//
//   AIST++ / EDGE pkl   {smpl_poses (T, 72), smpl_trans (T, 3), smpl_scaling (1,) = [1.0]}
//                       float32, Y-up as AIST++ stores it (EDGE rotates to Z-up on loading).
//   AMASS npz           {poses (T, 156), trans (T, 3), betas (16,), gender 'neutral',
//                       mocap_framerate ()}, float64, Z-up as AMASS stores it (its fits live in a
//                       Z-up world; loaders such as HumanML3D's rotate from there), so no change
//                       of axes. poses is SMPL-H's layout: 22 body joints (66 values) then 30
//                       hand joints; SMPL's two hand joints (22, 23) have no SMPL-H counterpart
//                       and are dropped, the fingers stay zero (flat hands).
//   SMPL-X npz          {poses (T, 165), trans (T, 3), betas (10,), gender 'neutral',
//                       mocap_frame_rate ()}, float64, Z-up: what the SMPL-X Blender add-on's
//                       "Add Animation" reads (its AMASS format). poses is SMPL-X's layout: 22
//                       body joints (SMPL's 0-21), jaw, two eyes, 30 finger joints, all but the
//                       body zero. SMPL-X's body has its own rest offsets, so the same rotations
//                       pose it close to, not exactly on, Troupe's skeleton (docs/exports.md).
//
// Betas are zero: Troupe's skeleton is SMPL's mean shape.
#include <string>

#include "export/motion_file.h"

namespace troupe::exporting {

// Each writes atomically and throw Error naming `path`.
void write_aistpp_pkl(const std::string& path, const GroupMotion& motion, int64_t dancer);
void write_amass_npz(const std::string& path, const GroupMotion& motion, int64_t dancer);
void write_smplx_npz(const std::string& path, const GroupMotion& motion, int64_t dancer);

}  // namespace troupe::exporting
