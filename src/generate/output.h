#pragma once
// The output folder of `troupe generate` / `troupe demo`:
//
//   motion.npz          poses (C,T,72), trans (C,T,3), joints (C,T,24,3), contacts (C,T,4), fps, up
//   music.wav           the song (mono PCM16, its own rate), in sync with frame 0
//   trajectories.json   per dancer: the requested floor path and the generated root path
//   report.json         generate/report.h
//   viewer.html         the licence-free viewer, playing music.wav
//   exports/            what `troupe export --to all` writes (export/export.h): GLB (+ wav),
//                       BVH and SMPL files per dancer, trajectories CSV, and dance.blend and
//                       dance.fbx when Blender is installed (unless with_blender is false)
//
// Everything is written into DIR.partial and moved into place at the end, so a failed run
// leaves nothing half-written under DIR.
#include <nlohmann/json.hpp>

#include <string>

#include "audio/decode.h"
#include "generate/pipeline.h"
#include "viewer/viewer_page.h"

namespace troupe::generate {

// Throws Error naming `dir` when it exists and is neither empty nor an earlier Troupe output, or
// cannot be written. Neither a missing nor a failing Blender stops it (a failure is a warning).
void write_output(const std::string& dir, const Dance& dance, const audio::Audio& song, const nlohmann::json& report,
                  double min_distance, bool with_blender);

// The spans report.json's "edits" list says `troupe edit` regenerated, for the viewer to mark;
// entries that are not well-formed or do not fit a dance of these dancers and frames are left out.
std::vector<viewer::ViewerScene::EditedSpan> edited_spans(const nlohmann::json& report, int dancer_count,
                                                          int frame_count);

// Where to point a user: viewer.html's path.
std::string viewer_path(const std::string& dir);

}  // namespace troupe::generate
