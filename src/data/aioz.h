#pragma once
// The AIOZ-GDance layout (peers_and_users.md §4, tcdiff_reference.md §1.1), which Troupe-Synth
// writes too:
//
//   DIR/motions_smpl/<seq>.pkl   {smpl_poses (P, T, 72), root_trans (P, T, 3), smpl_betas, meta}
//   DIR/musics/<seq>.wav         music aligned with frame 0 (also named musics438/ or music/)
//   DIR/{train,val,test}_split_sequence_names.txt, or the early single split_sequence_names.txt
//
// Motion is SMPL axis-angle, Y-up, 30 fps; it is turned Z-up here, once, through the motion core.
#include <map>
#include <string>
#include <vector>

#include "data/pickle.h"
#include "motion/smpl_motion.h"

namespace troupe::data {

constexpr double kAiozFps = 30.0;

// The folder names seen in the wild, in the order they are looked for.
extern const std::vector<std::string> kMotionFolderNames;  // motions_smpl, motions
extern const std::vector<std::string> kMusicFolderNames;   // musics, musics438, music, wavs

struct SequenceFiles {
  std::string name;
  // "train", "val" or "test" from the split lists; "all" when the dataset has none, or lists its
  // sequences in the single early split_sequence_names.txt; "unsplit" when no list names it.
  std::string split;
  std::string motion_path;
  std::string music_path;  // empty when no music file exists for the sequence
};

struct DatasetLayout {
  std::string root, motion_dir, music_dir;  // music_dir empty when no music folder exists
  std::vector<std::string> split_files;     // the split lists found
  std::vector<SequenceFiles> sequences;     // sorted by name
  // One line per split list that names sequences with no motion file ("<list>: ..."), for the
  // caller to show: those names are left out, never read.
  std::vector<std::string> warnings;
};

// Finds the folders and split lists under `root` and lists every motion file with its split.
// Throws Error naming `root` when it has no motion folder, and naming a split file that lists a
// sequence in two splits; a split file naming sequences that are not there is a warning.
DatasetLayout scan_dataset(const std::string& root);

// One sequence, every dancer, Z-up.
struct GroupSequence {
  std::string name;
  motion::SmplMotion motion;  // poses (P, T, 24, 3), trans (P, T, 3), float64
  int64_t dancers() const { return motion.poses.size(0); }
  int64_t frames() const { return motion.poses.size(1); }
};

// Reads a motion pickle (keys smpl_poses/root_trans, or q/pos as TCDiff's split copies name them;
// 69-value poses take their root orientation from smpl_orients) and converts it Y-up -> Z-up.
// Throws Error naming the file for a missing key, wrong shapes, a dancer count that disagrees
// between keys, zero frames, or a non-finite value.
GroupSequence read_sequence(const std::string& motion_path, const std::string& name);

// A tensor as the float32 NumPy array AIOZ-GDance pickles hold (for writers of the layout).
PickleValue float32_array(const torch::Tensor& tensor);

// The dancer count and frame count of a motion pickle without converting it (for `data info`).
struct SequenceSize {
  int64_t dancers = 0, frames = 0;
};
SequenceSize read_sequence_size(const std::string& motion_path);

}  // namespace troupe::data
