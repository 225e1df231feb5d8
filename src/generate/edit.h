#pragma once
// Editing a dance (`troupe edit`, docs/editing.md): a `troupe generate` output with part of it
// regenerated (some dancers, a time span, the upper or lower body) and the rest kept bit for
// bit. The denoiser inpaints: every DDIM step holds the kept part at its known values, noised to
// the step's level, so what is regenerated continues it. The span's edges are blended over a
// margin on each side; outside span and margins, and for kept dancers and joints, the new
// folder's motion equals the old one exactly. Floor paths are kept (the trajectory is the
// denoiser's condition), so spacing between dancers is what it was, unless a formation plan
// gives the span new ones. Extending continues the dance on a longer song: the new frames are a
// span after the old end, their paths from the DBN (or a plan), their motion inpainted from the
// old dance's last frames. Trimming cuts a span out, motion and music, and regenerates nothing.
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "export/motion_file.h"
#include "generate/pipeline.h"

namespace troupe::generate {

enum class BodyParts { kBody, kUpper, kLower };
BodyParts parse_body_parts(const std::string& name);  // "body", "upper", "lower"; Error otherwise
std::string body_parts_name(BodyParts parts);
// SMPL joints of each part: lower is the pelvis (the global orientation) and legs, upper the
// spine and everything above it.
std::vector<int64_t> joints_of(BodyParts parts);

// A generate (or edit) output folder, read back.
struct DanceFolder {
  std::string dir;
  nlohmann::json report;
  exporting::GroupMotion motion;  // motion.npz
  torch::Tensor requested;        // (C, T, 2) metres: trajectories.json's requested paths
  std::string trajectory_source;  // "plan" or "dbn"
  audio::Audio song;              // music.wav
};
// Throws Error naming `dir` and what is missing or wrong when it is not such a folder.
DanceFolder read_dance_folder(const std::string& dir);

struct EditRequest {
  std::vector<int64_t> dancers;     // the dancers to regenerate (0-based); empty: all of them
  std::optional<std::string> from, to;  // the span, as BeatGrid::time_of moments; default: all
  BodyParts parts = BodyParts::kBody;
  double margin_seconds = 0.25;     // each side of the span, 0 to 0.5
  // New floor paths over the span for every dancer: the plan's keyframes and swaps between the
  // kept positions at the span's start and, back again, at its end (control/plan.h).
  std::optional<control::FormationPlan> plan;
  // Continue the dance by this many seconds on the song given to edit_dance (which must be
  // that long): every dancer, the whole body; the span is what comes after the old end.
  double extend_seconds = 0;
  // Sampling, as generate's (GenerateOptions): seed, steps, guidance, precision, overlap, device.
  GenerateOptions sampling;
};

struct EditResult {
  Dance dance;
  nlohmann::json record;  // what report.json's "edit" says: span, dancers, parts, seed, model, source
};

// The edit of `folder` with `models` (which must be the model that made it), danced to `song`
// (the folder's, or a longer one to extend on) whose beats are `grid`. Throws Error for a
// dancer that does not exist, a span outside the song or empty, a margin out of range, a plan
// that cannot be met, a song too short to extend on, or another model.
EditResult edit_dance(const DanceFolder& folder, const audio::Audio& song, Models& models, const EditRequest& request,
                      const control::BeatGrid& grid);

// The music of motion frames [first, first + count) of `song` (frame k starts at k / 30 s).
audio::Audio music_of_frames(const audio::Audio& song, int64_t first, int64_t count);

struct Trimmed {
  Dance dance;
  audio::Audio song;
  nlohmann::json record;
};
// The frames of [from, to) (BeatGrid::time_of moments), motion and music, as they were. The
// rest must be at least `min_frames` long (a model window, so that it can be edited again).
Trimmed trim_dance(const DanceFolder& folder, const std::optional<std::string>& from,
                   const std::optional<std::string>& to, const control::BeatGrid& grid, int64_t min_frames);

}  // namespace troupe::generate
