#pragma once
// BVH, one file per dancer: the SMPL hierarchy with its fixed rest offsets, Y-up. The root has six
// channels (Xposition Yposition Zposition Zrotation Yrotation Xrotation), every other joint three
// (Zrotation Yrotation Xrotation), in degrees, so each local rotation is Rz * Ry * Rx. Leaves
// (head, hands, feet) end in an End Site that continues their bone by half its length.
#include <string>
#include <vector>

#include "export/motion_file.h"

namespace troupe::exporting {

enum class LengthUnit { kMetres, kCentimetres };
enum class JointNaming { kSmpl, kMixamo };  // kMixamo: Hips, LeftUpLeg, ... without a "mixamorig:" prefix

struct BvhOptions {
  LengthUnit units = LengthUnit::kMetres;
  JointNaming names = JointNaming::kSmpl;
};

// The 24 joint names in SMPL's joint order.
const std::vector<std::string>& joint_names(JointNaming naming);

// The BVH text of one dancer.
std::string bvh_text(const GroupMotion& motion, int64_t dancer, const BvhOptions& options);
// Writes bvh_text atomically; throws Error naming `path`.
void write_bvh(const std::string& path, const GroupMotion& motion, int64_t dancer, const BvhOptions& options);

}  // namespace troupe::exporting
