#include "eval/clips.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "audio/features.h"
#include "core/error.h"
#include "core/input.h"
#include "data/aioz.h"
#include "data/cache.h"
#include "export/motion_file.h"
#include "motion/representation.h"

namespace troupe::eval {
namespace fs = std::filesystem;

namespace {

constexpr char kMotionFile[] = "motion.npz";
// A 12-minute dance of 64 dancers writes about 60 MB of trajectories JSON.
constexpr size_t kMaxTrajectoriesBytes = size_t{256} << 20;
constexpr char kMusicFile[] = "music.wav";
constexpr char kTrajectoriesFile[] = "trajectories.json";
constexpr char kCacheManifest[] = "manifest.json";
constexpr char kEverySplit[] = "all";

// "val+test" -> {"val", "test"}; "all" stands for every sequence.
std::set<std::string> split_names(const std::string& selection) {
  std::set<std::string> names;
  std::stringstream in(selection);
  for (std::string name; std::getline(in, name, '+');) names.insert(name);
  return names;
}

bool selected(const std::set<std::string>& names, const std::string& split) {
  return names.count(kEverySplit) > 0 || names.count(split) > 0;
}

bool is_output(const fs::path& dir) { return fs::is_regular_file(dir / kMotionFile); }

bool is_dataset(const fs::path& dir) {
  return std::any_of(data::kMotionFolderNames.begin(), data::kMotionFolderNames.end(),
                     [&](const std::string& name) { return fs::is_directory(dir / name); });
}

std::vector<fs::path> output_subfolders(const fs::path& dir) {
  std::vector<fs::path> outputs;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_directory() && is_output(entry.path())) outputs.push_back(entry.path());
  std::sort(outputs.begin(), outputs.end());
  return outputs;
}

std::string kind_of(const fs::path& dir) {
  if (!fs::is_directory(dir)) fail_file(dir.string(), "not a directory");
  if (is_output(dir)) return "output";
  if (fs::is_regular_file(dir / kCacheManifest)) return "cache";
  if (is_dataset(dir)) return "dataset";
  if (!output_subfolders(dir).empty()) return "outputs";
  fail_file(dir.string(), std::string("holds no ") + kMotionFile + ", no output folders with one, no dataset (" +
                              data::kMotionFolderNames.front() + "/) and no cache (" + kCacheManifest + ")");
}

void check_fps(const std::string& source, double fps, const ClipLoadOptions& options) {
  if (std::abs(fps - options.fps) > 1e-9)
    fail_file(source, "motion is at " + std::to_string(fps) + " fps; evaluation expects " + std::to_string(options.fps));
}

// --music names one file per clip; without it the clip's own music, when it has one.
std::string music_path(const std::string& name, const std::string& own_music, const ClipLoadOptions& options) {
  if (options.music_dir.empty()) return own_music;
  const std::string path = (fs::path(options.music_dir) / (name + ".wav")).string();
  if (!fs::is_regular_file(path)) fail_file(path, "missing (the --music folder needs <clip name>.wav per clip)");
  return path;
}

std::vector<double> beat_times(const std::string& music, const ClipLoadOptions& options) {
  std::vector<double> times;
  if (music.empty() || !options.track_beats) return times;
  for (size_t frame : audio::file_beats(music).beats) times.push_back(static_cast<double>(frame) / audio::kEdgeFps);
  return times;
}

void add_clip(ClipSet& set, const std::string& name, const exporting::GroupMotion& motion,
              const std::string& own_music, const ClipLoadOptions& options) {
  GroupClip clip;
  clip.joints = motion.joints;
  clip.smpl = motion.smpl;
  clip.contacts = motion.contacts;
  clip.music_beat_times = beat_times(music_path(name, own_music, options), options);
  set.names.push_back(name);
  set.clips.push_back(std::move(clip));
}

// trajectories.json's requested floor paths (generate/output.h) as (C, T, 2), checked against
// the motion's size.
torch::Tensor requested_trajectory(const std::string& path, int64_t dancers, int64_t frames) {
  std::vector<double> values;
  int64_t paths = 0;
  try {
    const auto file = nlohmann::json::parse(read_text_file(path, kMaxTrajectoriesBytes, "a trajectories file (JSON)"));
    for (const auto& dancer : file.at("dancers")) {
      const auto xy = dancer.at("requested_xy").get<std::vector<std::array<double, 2>>>();
      if (static_cast<int64_t>(xy.size()) != frames)
        fail_file(path, "dancer " + std::to_string(paths) + "'s requested path has " + std::to_string(xy.size()) +
                            " frames, the motion " + std::to_string(frames));
      for (const auto& point : xy) values.insert(values.end(), point.begin(), point.end());
      ++paths;
    }
  } catch (const nlohmann::json::exception& e) {
    fail_file(path, "not a trajectories file: " + clip(e.what()));
  }
  if (paths != dancers)
    fail_file(path, "has " + std::to_string(paths) + " requested paths for " + std::to_string(dancers) + " dancers");
  return torch::tensor(values, torch::kFloat64).reshape({dancers, frames, 2});
}

void read_output(ClipSet& set, const fs::path& dir, const ClipLoadOptions& options) {
  const std::string source = (dir / kMotionFile).string();
  const exporting::GroupMotion motion = exporting::read_group_motion(source);
  check_fps(source, motion.fps, options);
  const fs::path own_music = dir / kMusicFile;
  add_clip(set, dir.filename().string(), motion, fs::is_regular_file(own_music) ? own_music.string() : "",
           options);
  const fs::path trajectories = dir / kTrajectoriesFile;
  if (fs::is_regular_file(trajectories))
    set.clips.back().requested_trajectory =
        requested_trajectory(trajectories.string(), motion.dancers(), motion.frames());
}

void read_dataset(ClipSet& set, const ClipLoadOptions& options) {
  check_fps(set.path, data::kAiozFps, options);
  const auto splits = split_names(options.split);
  for (const auto& files : data::scan_dataset(set.path).sequences) {
    if (!selected(splits, files.split)) continue;
    const data::GroupSequence sequence = data::read_sequence(files.motion_path, files.name);
    add_clip(set, files.name, exporting::group_motion_from_smpl(sequence.motion, data::kAiozFps), files.music_path,
             options);
  }
}

// The cache stores each sequence's un-normalized 151-d frames; decoding and FK give the joints.
void read_cache(ClipSet& set, const ClipLoadOptions& options) {
  check_fps(set.path, data::kAiozFps, options);
  const auto splits = split_names(options.split);
  const data::DatasetCache cache = data::DatasetCache::open(set.path);
  for (const auto& [split, contents] : cache.manifest().splits) {
    if (!selected(splits, split)) continue;
    for (size_t i = 0; i < contents.sequences.size(); ++i) {
      const auto decoded = motion::decode_motion(cache.sequence_motion(split, i).to(torch::kFloat64));
      add_clip(set, contents.sequences[i].name, exporting::group_motion_from_smpl(decoded.motion, data::kAiozFps), "",
               options);
    }
  }
}

}  // namespace

ClipSet load_clips(const std::string& path, const ClipLoadOptions& options) {
  ClipSet set{path, kind_of(path), "", {}, {}};
  if (set.kind == "output") {
    read_output(set, path, options);
  } else if (set.kind == "outputs") {
    for (const auto& dir : output_subfolders(path)) read_output(set, dir, options);
  } else {
    set.split = options.split;
    set.kind == "dataset" ? read_dataset(set, options) : read_cache(set, options);
  }
  if (set.clips.empty()) fail_file(path, "no sequence in split '" + options.split + "'");
  return set;
}

}  // namespace troupe::eval
