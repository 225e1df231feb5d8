#pragma once
// `troupe synth`: Troupe-Synth, a licence-free group-dance dataset written in exactly the
// AIOZ-GDance layout (data/aioz.h), so the same reader, preparation and training run on it:
//
//   DIR/motions_smpl/<seq>.pkl        smpl_poses (P, T, 72), root_trans (P, T, 3), Y-up, 30 fps
//   DIR/musics/<seq>.wav              the synthesized song, PCM16 mono
//   DIR/annotations/<seq>.json        ground truth: style, bpm, beats, sections, formations, swaps
//   DIR/{train,val,test}_split_sequence_names.txt
//   DIR/troupe_synth.json             the options that made it
//
// A sequence is one song of one style; its dancers hold a formation per 8-bar section, move to
// the next one in the bar before each section and may swap places mid-section, on
// collision-free paths (control/path_planner.h); their bodies dance the style's phrases in
// unison or in canon (synth/choreography.h).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace troupe::synth {

struct SynthOptions {
  int sequences = 20;
  std::vector<int> dancer_counts = {2, 3, 4, 5};  // used in turn, so every count gets its share
  double seconds = 30;
  uint64_t seed = 0;
  int sample_rate = 44100;
  double min_distance = 0.5;  // between any two roots at every frame
  int threads = 1;
  std::function<void(size_t, size_t)> progress;  // (done, total), one call at a time
};

constexpr const char* kSynthMarkerFile = "troupe_synth.json";

// The name of sequence `index` of a dataset made with `seed`: the AIOZ pattern
// <video>_<clip>_<first frame>_<end frame>.
std::string synth_sequence_name(uint64_t seed, int index, int64_t frames);

// The split of sequence `index`: every tenth (from 1) is "val", every tenth from 2 "test", the
// rest "train" (80/10/10, as AIOZ-GDance).
std::string synth_split(int index);

// Writes the dataset into `out_dir` atomically (built beside it, then moved into place). Throws
// Error for bad options, and naming `out_dir` when it exists and is not a Troupe-Synth dataset.
void write_synth_dataset(const std::string& out_dir, const SynthOptions& options);

}  // namespace troupe::synth
