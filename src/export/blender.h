#pragma once
// Files that Blender itself writes, from one headless run of the script shipped with Troupe
// (src/export/blender/troupe_blender.py, embedded in the program so it needs no files at run
// time): a .blend that opens ready to play (one armature and capsule body per dancer in its viewer
// colour, each with its own action; the scene's fps and frame range, the music as a sound strip
// from frame 1, a floor, a camera on the group) and an FBX from Blender's own exporter (one
// armature per dancer, every frame baked, metres declared as the file's unit).
//
// Blender is found as `blender` on PATH (Debian: apt-get install blender).
#include <string>

#include "export/bvh.h"
#include "export/motion_file.h"

namespace troupe::exporting {

bool blender_available();
// "needs Blender ..., install ..." for errors that name what asked for it.
std::string blender_missing_problem();

struct BlenderFiles {
  std::string blend, fbx;  // where to write them; empty: not wanted
  std::string audio_wav;   // the .blend's music (a WAV); empty: none
  JointNaming names = JointNaming::kSmpl;  // the bones' names within each dancer's armature
};

// Runs Blender once in `work_dir` (created; its input, output and log stay there) and moves the
// files into place only when it succeeded. Throws Error naming the first wanted file when Blender
// is missing or fails, with Blender's reason.
void write_with_blender(const GroupMotion& motion, const BlenderFiles& files, const std::string& work_dir);

}  // namespace troupe::exporting
