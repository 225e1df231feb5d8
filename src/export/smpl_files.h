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
//
// Betas are zero: Troupe's skeleton is SMPL's mean shape.
#include <string>

#include "export/motion_file.h"

namespace troupe::exporting {

// Both write atomically and throw Error naming `path`.
void write_aistpp_pkl(const std::string& path, const GroupMotion& motion, int64_t dancer);
void write_amass_npz(const std::string& path, const GroupMotion& motion, int64_t dancer);

}  // namespace troupe::exporting
