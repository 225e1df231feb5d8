// Troupe-Synth as a dataset: every invariant is measured from the written files, read back
// through the same AIOZ-GDance reader users run on the real data.
#include "synth/dataset.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "audio/decode.h"
#include "core/error.h"
#include "data/aioz.h"
#include "motion/skeleton.h"
#include "synth/joint_limits.h"

namespace troupe::synth {
namespace {

namespace fs = std::filesystem;

constexpr double kSeconds = 12;

std::string temp_dir(const std::string& tag) {
  return (fs::temp_directory_path() / ("troupe_synth_" + tag + "_" + std::to_string(::getpid()))).string();
}

SynthOptions small_options(uint64_t seed) {
  SynthOptions options;
  options.sequences = 3;
  options.dancer_counts = {2, 3, 5};
  options.seconds = kSeconds;
  options.seed = seed;
  options.sample_rate = 22050;
  options.threads = 2;
  return options;
}

// One dataset shared by the tests that only read it.
class SynthDataset : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    torch::set_num_threads(1);
    dir_ = temp_dir("shared");
    fs::remove_all(dir_);
    write_synth_dataset(dir_, small_options(7));
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static data::DatasetLayout layout() { return data::scan_dataset(dir_); }
  static nlohmann::json annotations(const std::string& name) {
    std::ifstream in(fs::path(dir_) / "annotations" / (name + ".json"));
    return nlohmann::json::parse(in);
  }
  // Z-up joints (P, T, 24, 3) of a sequence as written.
  static torch::Tensor joints(const data::GroupSequence& s) {
    return motion::forward_kinematics_axis_angle(motion::smpl_skeleton(), s.motion.poses, s.motion.trans);
  }
  static std::string dir_;
};
std::string SynthDataset::dir_;

TEST_F(SynthDataset, ReadsBackInTheAiozLayoutWithSplitsAndMusic) {
  const auto l = layout();
  ASSERT_EQ(l.sequences.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const auto& files = l.sequences[static_cast<size_t>(i)];
    EXPECT_EQ(files.name, synth_sequence_name(7, i, static_cast<int64_t>(kSeconds * 30)));
    EXPECT_EQ(files.split, synth_split(i));
    const auto music = audio::decode_file(files.music_path);
    EXPECT_NEAR(static_cast<double>(music.samples.size()) / music.sample_rate, kSeconds, 1e-3);
    const auto s = data::read_sequence(files.motion_path, files.name);
    EXPECT_EQ(s.dancers(), (std::vector<int64_t>{2, 3, 5})[static_cast<size_t>(i)]);
    EXPECT_EQ(s.frames(), static_cast<int64_t>(kSeconds * 30));
  }
}

TEST_F(SynthDataset, RootsNeverComeCloserThanTheMinimumDistance) {
  for (const auto& files : layout().sequences) {
    const auto s = data::read_sequence(files.motion_path, files.name);
    const auto xy = s.motion.trans.narrow(2, 0, 2);  // (P, T, 2), Z-up floor
    double closest = 1e9;
    for (int64_t a = 0; a < s.dancers(); ++a) {
      for (int64_t b = a + 1; b < s.dancers(); ++b) {
        closest = std::min(closest, (xy[a] - xy[b]).norm(2, -1).min().item<double>());
      }
    }
    EXPECT_GE(closest, 0.5) << files.name;
  }
}

// A foot is "down" while its ankle is within 2 cm of its lowest height in the clip; while down it
// must not slide. Independent of the 0.01 m/frame contact rule the features use.
TEST_F(SynthDataset, FeetDoNotSlideWhileDown) {
  for (const auto& files : layout().sequences) {
    const auto j = joints(data::read_sequence(files.motion_path, files.name));
    for (int64_t d = 0; d < j.size(0); ++d) {
      for (const int64_t ankle : {7, 8}) {
        const auto foot = j[d].select(1, ankle);  // (T, 3)
        const auto down = (foot.select(1, 2) < foot.select(1, 2).min() + 0.005);
        const auto step = (foot.narrow(0, 1, foot.size(0) - 1) - foot.narrow(0, 0, foot.size(0) - 1))
                              .narrow(1, 0, 2)
                              .norm(2, -1);  // horizontal motion per frame
        const auto both_down = down.narrow(0, 1, down.size(0) - 1) & down.narrow(0, 0, down.size(0) - 1);
        ASSERT_GT(both_down.sum().item<int64_t>(), j.size(1) / 4) << files.name << " dancer " << d;
        EXPECT_LT(step.masked_select(both_down).max().item<double>(), 0.005) << files.name << " dancer " << d;
      }
    }
  }
}

TEST_F(SynthDataset, StepsTouchDownNearBeats) {
  int steps = 0, on_beat = 0;
  for (const auto& files : layout().sequences) {
    const auto j = joints(data::read_sequence(files.motion_path, files.name));
    const auto beats = annotations(files.name)["beat_times"].get<std::vector<double>>();
    const double half_beat = (beats[1] - beats[0]) / 2;
    for (int64_t d = 0; d < j.size(0); ++d) {
      for (const int64_t ankle : {7, 8}) {
        const auto z = j[d].select(1, ankle).select(1, 2);
        const double floor = z.min().item<double>();
        bool airborne = false;
        for (int64_t t = 0; t < z.size(0); ++t) {
          const double h = z[t].item<double>() - floor;
          if (h > 0.03) airborne = true;
          if (airborne && h < 0.005) {  // touch-down
            airborne = false;
            ++steps;
            const double time = static_cast<double>(t) / 30.0;
            const double from_grid = std::remainder(time, half_beat);  // beats start at t = 0
            on_beat += std::abs(from_grid) <= 2.5 / 30.0;
          }
        }
      }
    }
  }
  ASSERT_GT(steps, 20);
  EXPECT_GE(static_cast<double>(on_beat) / steps, 0.9) << on_beat << " of " << steps;
}

TEST_F(SynthDataset, JointsStayWithinHumanLimits) {
  for (const auto& files : layout().sequences) {
    // Limits are defined in SMPL's own (Y-up) frame; local joints are the same in both frames.
    const auto report = check_joint_limits(data::read_sequence(files.motion_path, files.name).motion.poses);
    EXPECT_TRUE(report.ok()) << files.name << ": " << report.summary();
  }
}

TEST_F(SynthDataset, AnnotationsDescribeTheSong) {
  const auto l = layout();
  const auto notes = annotations(l.sequences[0].name);
  const double bpm = notes["bpm"].get<double>();
  EXPECT_GE(bpm, 80);
  EXPECT_LE(bpm, 160);
  const auto beats = notes["beat_times"].get<std::vector<double>>();
  EXPECT_NEAR(beats[1] - beats[0], 60.0 / bpm, 1e-9);
  EXPECT_EQ(notes["frames"].get<int64_t>(), static_cast<int64_t>(kSeconds * 30));
  EXPECT_EQ(notes["dancers"].get<int64_t>(), 2);
  for (const auto& section : notes["sections"]) EXPECT_FALSE(section["formation"].get<std::string>().empty());
}

TEST_F(SynthDataset, CPythonAndNumPyLoadTheMotionPickles) {
  const std::string python = "/usr/bin/python3";
  if (std::system((python + " -c 'import numpy' >/dev/null 2>&1").c_str()) != 0) GTEST_SKIP() << "no NumPy";
  const auto files = layout().sequences[2];
  const std::string check = python + " -c \"import pickle, numpy as np; d = pickle.load(open('" + files.motion_path +
                            "', 'rb')); assert d['smpl_poses'].shape == (5, 360, 72), d['smpl_poses'].shape; "
                            "assert d['root_trans'].dtype == np.float32; assert d['meta']['orig_end'] == 360\"";
  EXPECT_EQ(std::system(check.c_str()), 0);
}

std::string bytes_of(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(SynthWriter, TheSameSeedWritesTheSameFilesAndAnotherSeedOthers) {
  torch::set_num_threads(1);
  const std::string a = temp_dir("a"), b = temp_dir("b"), c = temp_dir("c");
  SynthOptions options = small_options(3);
  options.sequences = 1;
  options.seconds = 6;
  write_synth_dataset(a, options);
  options.threads = 1;  // thread count must not matter
  write_synth_dataset(b, options);
  options.seed = 4;
  write_synth_dataset(c, options);
  const auto name_a = data::scan_dataset(a).sequences[0].name;
  EXPECT_EQ(bytes_of(fs::path(a) / "motions_smpl" / (name_a + ".pkl")), bytes_of(fs::path(b) / "motions_smpl" / (name_a + ".pkl")));
  EXPECT_EQ(bytes_of(fs::path(a) / "musics" / (name_a + ".wav")), bytes_of(fs::path(b) / "musics" / (name_a + ".wav")));
  const auto name_c = data::scan_dataset(c).sequences[0].name;
  EXPECT_NE(bytes_of(fs::path(a) / "musics" / (name_a + ".wav")), bytes_of(fs::path(c) / "musics" / (name_c + ".wav")));
  for (const auto& dir : {a, b, c}) fs::remove_all(dir);
}

TEST(SynthWriter, RefusesToReplaceAFolderItDidNotWrite) {
  const std::string dir = temp_dir("precious");
  fs::create_directories(dir);
  std::ofstream(fs::path(dir) / "thesis.tex") << "mine";
  try {
    write_synth_dataset(dir, small_options(1));
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(dir + ": exists and is not a Troupe-Synth dataset"), std::string::npos);
  }
  EXPECT_TRUE(fs::exists(fs::path(dir) / "thesis.tex"));
  fs::remove_all(dir);
}

TEST(SynthWriter, BadOptionsAreRefused) {
  SynthOptions options = small_options(1);
  options.dancer_counts = {0};
  EXPECT_THROW(write_synth_dataset(temp_dir("bad"), options), Error);
  options = small_options(1);
  options.seconds = 2;
  EXPECT_THROW(write_synth_dataset(temp_dir("bad"), options), Error);
  EXPECT_FALSE(fs::exists(temp_dir("bad") + ".partial"));
}

}  // namespace
}  // namespace troupe::synth
