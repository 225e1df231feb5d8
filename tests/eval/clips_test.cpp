// `troupe eval`'s inputs (eval/clips.h) on a small Troupe-Synth dataset, its cache and
// hand-made output folders, and the per-dancer-count report (eval/clip_report.h).
#include "eval/clips.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "bodies.h"
#include "common/error_of.h"
#include "data/aioz.h"
#include "data/prepare.h"
#include "eval/clip_report.h"
#include "export/motion_file.h"
#include "synth/dataset.h"

namespace troupe::eval {
namespace {
namespace fs = std::filesystem;
using troupe::testing::error_of;

constexpr uint64_t kSeed = 7;
constexpr int64_t kFrames = 180;  // 6 s at 30 fps

// 4 sequences of 6 s: dancer counts 2, 3, 2, 3 in turn; splits train, val, test, train.
class Clips : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::temp_directory_path() / ("troupe_eval_clips_" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    synth::SynthOptions options;
    options.sequences = 4;
    options.dancer_counts = {2, 3};
    options.seconds = 6;
    options.seed = kSeed;
    options.sample_rate = 22050;
    synth::write_synth_dataset(dataset(), options);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }

  static std::string dataset() { return (*root_ / "synth").string(); }
  static std::string path(const std::string& name) { return (*root_ / name).string(); }
  static std::string sequence(int index) { return synth::synth_sequence_name(kSeed, index, kFrames); }
  static std::string sequence_file(int index) { return dataset() + "/motions_smpl/" + sequence(index) + ".pkl"; }

  // An output folder of sequence `index` as `troupe generate` lays it out, motion at `fps`.
  static std::string output_of(int index, const std::string& name, double fps = 30.0) {
    const fs::path dir = path(name);
    fs::create_directories(dir);
    auto motion = exporting::read_motion_input(sequence_file(index));
    motion.fps = fps;
    exporting::write_group_motion((dir / "motion.npz").string(), motion);
    fs::copy_file(dataset() + "/musics/" + sequence(index) + ".wav", dir / "music.wav",
                  fs::copy_options::overwrite_existing);
    return dir.string();
  }

  // trajectories.json with `frames` points per dancer: dancer d at (d, t / 100).
  static void write_requested_paths(const std::string& dir, int64_t dancers, int64_t frames) {
    nlohmann::json list = nlohmann::json::array();
    for (int64_t d = 0; d < dancers; ++d) {
      nlohmann::json xy = nlohmann::json::array();
      for (int64_t t = 0; t < frames; ++t) xy.push_back({static_cast<double>(d), t / 100.0});
      list.push_back({{"dancer", d}, {"requested_xy", xy}});
    }
    std::ofstream(dir + "/trajectories.json") << nlohmann::json{{"fps", 30}, {"dancers", list}}.dump();
  }

  static ClipLoadOptions split(const std::string& name) {
    ClipLoadOptions options;
    options.split = name;
    return options;
  }

  static fs::path* root_;
};
fs::path* Clips::root_ = nullptr;

TEST_F(Clips, DatasetSplitsSelectTheirSequences) {
  const auto train = load_clips(dataset(), split("train"));
  EXPECT_EQ(train.kind, "dataset");
  EXPECT_EQ(train.names, (std::vector<std::string>{sequence(0), sequence(3)}));
  EXPECT_EQ(load_clips(dataset(), split("val+test")).names, (std::vector<std::string>{sequence(1), sequence(2)}));
  const auto all = load_clips(dataset(), split("all"));
  ASSERT_EQ(all.clips.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(all.clips[i].joints.sizes().vec(), (std::vector<int64_t>{2 + i % 2, kFrames, 24, 3})) << i;
    EXPECT_FALSE(all.clips[i].requested_trajectory.defined());
  }
}

TEST_F(Clips, JointsAreTheSequencesForwardKinematicsZUp) {
  const auto clip = load_clips(dataset(), split("test")).clips.at(0);
  const auto sequence = data::read_sequence(sequence_file(2), "test");
  // The pelvis is joint 0: exactly the Z-up root translation.
  EXPECT_TRUE(torch::allclose(clip.joints.select(2, 0), sequence.motion.trans, 0, 1e-9));
  // Standing dancers: the head (joint 15) is above the pelvis along +z.
  EXPECT_TRUE((clip.joints.select(2, 15).select(-1, 2) > clip.joints.select(2, 0).select(-1, 2)).all().item<bool>());
}

TEST_F(Clips, BeatsComeFromTheSongAndOnlyWhenAsked) {
  // Troupe-Synth annotates the beats it composed: every tracked beat falls on one of them.
  const auto annotation =
      nlohmann::json::parse(std::ifstream(dataset() + "/annotations/" + sequence(2) + ".json"));
  const auto composed = annotation.at("beat_times").get<std::vector<double>>();
  const auto tracked = load_clips(dataset(), split("test")).clips.at(0).music_beat_times;
  ASSERT_GE(tracked.size(), 4u);
  for (double t : tracked) {
    double nearest = 1e9;
    for (double c : composed) nearest = std::min(nearest, std::abs(t - c));
    EXPECT_LT(nearest, 0.07) << t;  // two frames at 30 fps
  }
  auto without = split("test");
  without.track_beats = false;
  EXPECT_TRUE(load_clips(dataset(), without).clips.at(0).music_beat_times.empty());
}

TEST_F(Clips, CacheGivesTheDatasetsJoints) {
  data::PrepareOptions options;
  options.cache.window = 60;
  options.cache.stride = 30;  // windows from 0 to 120 cover all 180 frames
  data::prepare_dataset(dataset(), path("cache"), options);
  const auto cached = load_clips(path("cache"), split("all"));
  const auto read = load_clips(dataset(), split("all"));
  EXPECT_EQ(cached.kind, "cache");
  std::map<std::string, torch::Tensor> by_name;
  for (size_t i = 0; i < read.names.size(); ++i) by_name[read.names[i]] = read.clips[i].joints;
  ASSERT_EQ(cached.names.size(), 4u);
  for (size_t i = 0; i < cached.names.size(); ++i) {
    EXPECT_TRUE(cached.clips[i].music_beat_times.empty());  // a cache holds features, not songs
    // float32 storage of 6D rotations and roots: sub-millimetre agreement after FK.
    const auto difference = (cached.clips[i].joints - by_name.at(cached.names[i])).abs().max().item<double>();
    EXPECT_LT(difference, 1e-4) << cached.names[i];
  }
}

TEST_F(Clips, OutputFolderBringsItsMusicAndRequestedPaths) {
  const auto dir = output_of(1, "out_one");
  write_requested_paths(dir, 3, kFrames);
  const auto set = load_clips(dir, {});
  EXPECT_EQ(set.kind, "output");
  EXPECT_EQ(set.names, std::vector<std::string>{"out_one"});
  const auto& clip = set.clips.at(0);
  ASSERT_TRUE(clip.requested_trajectory.defined());
  EXPECT_EQ(clip.requested_trajectory.sizes().vec(), (std::vector<int64_t>{3, kFrames, 2}));
  EXPECT_DOUBLE_EQ(clip.requested_trajectory[2][50][0].item<double>(), 2.0);
  EXPECT_DOUBLE_EQ(clip.requested_trajectory[2][50][1].item<double>(), 0.5);
  // music.wav is the dataset's song, so the beats are the dataset sequence's.
  EXPECT_EQ(clip.music_beat_times, load_clips(dataset(), split("val")).clips.at(0).music_beat_times);
}

TEST_F(Clips, FolderOfOutputsIsReadInNameOrderWithMusicFromElsewhere) {
  const fs::path parent = path("outputs");
  fs::create_directories(parent / "not_an_output");  // folders without motion.npz are ignored
  output_of(3, "outputs/b");
  output_of(0, "outputs/a");
  fs::create_directories(path("songs"));
  for (const char* name : {"a", "b"}) fs::copy_file(dataset() + "/musics/" + sequence(1) + ".wav", path("songs") + "/" + name + ".wav");
  ClipLoadOptions options;
  options.music_dir = path("songs");
  const auto set = load_clips(parent.string(), options);
  EXPECT_EQ(set.kind, "outputs");
  EXPECT_EQ(set.names, (std::vector<std::string>{"a", "b"}));
  const auto val_beats = load_clips(dataset(), split("val")).clips.at(0).music_beat_times;
  EXPECT_EQ(set.clips.at(0).music_beat_times, val_beats);  // the --music song, not music.wav
}

TEST_F(Clips, BadInputsNameTheFileAndTheProblem) {
  const auto missing = path("missing");
  EXPECT_EQ(error_of([&] { load_clips(missing, {}); }), missing + ": not a directory");
  const auto fast = output_of(0, "at_60_fps", 60.0);
  EXPECT_EQ(error_of([&] { load_clips(fast, {}); }),
            fast + "/motion.npz: motion is at 60.000000 fps; evaluation expects 30.000000");
  const auto short_paths = output_of(0, "short_paths");
  write_requested_paths(short_paths, 2, kFrames - 1);
  EXPECT_EQ(error_of([&] { load_clips(short_paths, {}); }),
            short_paths + "/trajectories.json: dancer 0's requested path has 179 frames, the motion 180");
  const auto too_few = output_of(0, "too_few_paths");
  write_requested_paths(too_few, 1, kFrames);
  EXPECT_EQ(error_of([&] { load_clips(too_few, {}); }),
            too_few + "/trajectories.json: has 1 requested paths for 2 dancers");
  EXPECT_EQ(error_of([&] { load_clips(dataset(), split("holdout")); }), dataset() + ": no sequence in split 'holdout'");
}

// In-memory sets for the report: `count` clips of `dancers` dancers, `frames` frames each.
void add_clips(ClipSet& set, int64_t dancers, int count, int64_t frames, int seed) {
  for (int i = 0; i < count; ++i) {
    GroupClip clip;
    clip.joints = testing::body_zup(testing::dancing_poses(dancers, frames, 0.4, seed + i),
                                    testing::standing_roots(dancers, frames, 1.0, seed + i));
    set.names.push_back(std::to_string(dancers) + "-" + std::to_string(i));
    set.clips.push_back(clip);
  }
}

TEST(ClipReport, ScoresEveryClipThenEachDancerCountAgainstItsOwnCount) {
  ClipSet generated{"gen", "outputs", "", {}, {}}, reference{"ref", "dataset", "test", {}, {}};
  add_clips(generated, 2, 2, 150, 1);
  add_clips(generated, 3, 1, 150, 10);  // one window: too few to score on its own
  add_clips(generated, 4, 2, 150, 20);
  add_clips(reference, 2, 3, 150, 30);
  add_clips(reference, 4, 1, 150, 40);  // too few: count 4 is scored against the whole reference
  const auto report = evaluate_clip_sets(generated, reference, protocol_named("clean"));
  EXPECT_EQ(report["protocol"]["name"], "clean");
  EXPECT_FALSE(report["all"].contains("protocol"));  // stated once, at the top
  EXPECT_EQ(report["all"]["counts"]["generated_clips"], 5);
  EXPECT_EQ(report["all"]["counts"]["reference_clips"], 4);
  EXPECT_EQ(report["by_dancers"]["2"]["reference_dancers"], "same");
  EXPECT_EQ(report["by_dancers"]["2"]["counts"]["reference_clips"], 3);
  EXPECT_EQ(report["by_dancers"]["4"]["reference_dancers"], "all");
  EXPECT_EQ(report["by_dancers"]["4"]["counts"]["reference_clips"], 4);
  EXPECT_FALSE(report["by_dancers"].contains("3"));
  EXPECT_TRUE(report["skipped_dancer_counts"].contains("3"));
  EXPECT_EQ(report["generated"]["dancer_counts"], (nlohmann::json{{"2", 2}, {"3", 1}, {"4", 2}}));
  EXPECT_EQ(report["reference"]["split"], "test");
  EXPECT_FALSE(report["generated"].contains("split"));
}

TEST(ClipReport, TooFewWindowsNameTheSet) {
  ClipSet one{"one_clip", "output", "", {}, {}}, reference{"ref", "dataset", "all", {}, {}};
  add_clips(one, 2, 1, 299, 1);  // one 150-frame window under clean, one whole clip under gcd
  add_clips(reference, 2, 2, 150, 2);
  EXPECT_EQ(error_of([&] { evaluate_clip_sets(one, reference, protocol_named("clean")); }),
            "one_clip: 1 clip(s) give 1 scored window(s) under protocol 'clean'; evaluation needs at least 2");
  one.clips[0].joints = torch::cat({one.clips[0].joints, one.clips[0].joints.slice(1, 0, 1)}, 1);  // 300 frames
  EXPECT_NO_THROW(evaluate_clip_sets(one, reference, protocol_named("clean")));
  EXPECT_EQ(error_of([&] { evaluate_clip_sets(reference, one, protocol_named("gcd")); }),
            "one_clip: 1 clip(s) give 1 scored window(s) under protocol 'gcd'; evaluation needs at least 2");
}

}  // namespace
}  // namespace troupe::eval
