#pragma once
// A group GLB (glTF 2.0 binary): every dancer is its own SMPL skeleton under an untransformed
// parent node named "dancer<c>" (one node per joint, named "dancer<c>_<joint>", rest offsets as
// translations; Blender makes one armature of each) with a simple licence-free body of capsules,
// one per bone, skinned rigidly to the bone's parent joint, in the dancer's viewer colour. One
// animation, "dance", moves the whole group, so that glTF viewers play everyone together and
// Blender's importer gives each armature its own action of it: a rotation channel per joint and a
// translation channel per root, LINEAR, keyed at frame / fps. Y-up metres, as glTF requires.
#include <string>

#include "export/motion_file.h"

namespace troupe::exporting {

// Writes atomically; throws Error naming `path`.
void write_glb(const std::string& path, const GroupMotion& motion);

}  // namespace troupe::exporting
