#pragma once
// Formation plans: the JSON a user hands to `troupe generate --formation PLAN.json`, resolved
// against the song's beats into planner keyframes and swaps. The format is documented in
// docs/formation_plans.md.
#include <string>
#include <vector>

#include "control/path_planner.h"

namespace troupe::control {

// The song's beats, for plans that place keyframes and swaps on bars and beats.
struct BeatGrid {
  std::vector<double> beat_times;  // seconds, increasing
  int beats_per_bar = 4;
  double duration = 0;  // seconds; nothing may be planned after it

  bool has_beats() const { return beat_times.size() >= 2; }
  // Time of a fractional beat (0-based): linear between the song's beats, extended past either
  // end at the first or last beat interval. Needs has_beats().
  double time_of_beat(double beat) const;
  // A moment written as seconds ("12.5" or "12.5s"), a bar ("bar:4", its first beat, 0-based) or
  // a beat ("beat:10.5", 0-based). Throws Error naming `what` for anything else, and for bars and
  // beats of a song without beats.
  double time_of(const std::string& moment, const std::string& what) const;
};

struct FormationPlan {
  std::string source;  // the plan's file (or other name), for the planner's refusals
  std::vector<Keyframe> keyframes;
  std::vector<SwapEvent> swaps;
  PlannerOptions options;  // min_distance and max_speed from the plan, the rest default
};

// Parses and resolves a plan for `dancers` dancers. Errors are troupe::Error messages that start
// with source_name and name the keyframe or swap at fault. Values are checked here: distances
// and speeds positive and bounded, points on the stage, at most 5,000 keyframes and 5,000 swaps.
FormationPlan parse_plan(const std::string& json_text, const std::string& source_name, int dancers,
                         const BeatGrid& grid);

// The text of a plan file, refusing directories, missing files and files too large to be plans.
std::string read_plan_file(const std::string& path);

// parse_plan on the contents of a file, with its path as the source name.
FormationPlan load_plan(const std::string& path, int dancers, const BeatGrid& grid);

}  // namespace troupe::control
