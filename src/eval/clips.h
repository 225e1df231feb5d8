#pragma once
// Group clips for evaluate() read from the folders Troupe writes or reads (`troupe eval`):
//
//   output    DIR/motion.npz (+ music.wav, trajectories.json): one `troupe generate` output
//   outputs   DIR/<name>/motion.npz ...: a folder of such outputs, one clip each, sorted by name
//   dataset   the AIOZ-GDance layout (data/aioz.h), e.g. Troupe-Synth ground truth
//   cache     a prepared training cache (data/cache.h): motion only, no music
//
// The kind is recognised in this order. Joints come from the motion itself (motion.npz's joints,
// forward kinematics for dataset and cache sequences), Z-up metres.
#include <string>
#include <vector>

#include "eval/evaluate.h"

namespace troupe::eval {

struct ClipLoadOptions {
  // Which sequences of a dataset or cache: "train", "val", "test", "all" (every sequence,
  // split or not), or several joined by '+' as protocols name them ("val+test").
  std::string split = "all";
  // When set, every clip's music is <music_dir>/<clip name>.wav and must exist; otherwise an
  // output's music.wav or a dataset sequence's music file is used when there is one.
  std::string music_dir;
  bool track_beats = true;  // reference motion needs no beats, and tracking them is the slow part
  double fps = 30.0;        // the motion's frame rate evaluate() will assume; other rates are refused
};

struct ClipSet {
  std::string path;
  std::string kind;                // "output", "outputs", "dataset" or "cache"
  std::string split;               // the selection, for datasets and caches
  std::vector<std::string> names;  // per clip: output folder or sequence name
  std::vector<GroupClip> clips;
};

// Throws Error naming the folder or file: a missing folder, a folder of none of the kinds, a
// motion file that cannot be read or holds a non-finite value, an fps other than options.fps,
// requested trajectories that do not match the motion, a missing --music file, or no clip (a
// split the input does not have).
ClipSet load_clips(const std::string& path, const ClipLoadOptions& options);

}  // namespace troupe::eval
