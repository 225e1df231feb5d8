#pragma once
// Everything `troupe export` writes, in one call that writes all of it or nothing.
//
// Files in the output folder, for a motion named <name> (the input's base name):
//   glb        <name>.glb, and <name>.wav beside it when audio is given
//   bvh        <name>_dancer<c>.bvh
//   smpl-pkl   <name>_dancer<c>.pkl        AIST++/EDGE layout (smpl_files.h)
//   amass-npz  <name>_dancer<c>_amass.npz  AMASS layout (smpl_files.h)
//   smplx-npz  <name>_dancer<c>_smplx.npz  the SMPL-X Blender add-on's layout (smpl_files.h)
//   npz        <name>.npz                  the group motion file (motion_file.h)
//   csv        <name>_trajectories.csv and .json (trajectories.h)
//   blend      <name>.blend                written by Blender, with the music (blender.h)
//   fbx        <name>.fbx                  written by Blender's FBX exporter (blender.h)
// Dancers are numbered from 0, as in the arrays. "all" is every format, blend and fbx only when
// Blender is installed.
#include <string>
#include <vector>

#include "export/bvh.h"
#include "export/motion_file.h"

namespace troupe::exporting {

enum class Format { kGlb, kBvh, kSmplPkl, kAmassNpz, kSmplxNpz, kGroupNpz, kCsv, kBlend, kFbx };

// "glb", "bvh", "smpl-pkl", "amass-npz", "smplx-npz", "npz", "csv", "blend", "fbx" or "all";
// throws Error for other names, and for blend and fbx when Blender is not installed.
std::vector<Format> formats_named(const std::string& name);
bool needs_blender(Format format);
const std::vector<std::string>& format_names();  // the names above, "all" last

// The audio must last as long as the motion within this many seconds.
constexpr double kAudioLengthTolerance = 1.0;

struct ExportOptions {
  std::vector<Format> formats;
  std::string name = "motion";
  std::string audio_path;  // optional: the music, copied beside the GLB as <name>.wav and into the .blend
  BvhOptions bvh;          // its names are also the bones' names in the .blend and FBX
};

// Writes every requested file into `out_dir` (created if needed; other files in it are left
// alone, same-named ones replaced) and returns their paths. Files are first written to
// `out_dir`.partial, and moved into place only when all of them are, so an error leaves no partial
// output. Throws Error naming the input or the destination: an unreadable or mismatched audio
// file, an unwritable folder, a failed Blender. Blender runs once for blend and fbx together.
std::vector<std::string> export_motion(const GroupMotion& motion, const std::string& out_dir,
                                       const ExportOptions& options);

}  // namespace troupe::exporting
