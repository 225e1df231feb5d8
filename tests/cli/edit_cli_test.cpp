// `troupe edit` on the bundled model as a user runs it: generate -> edit -> edit, what is kept
// bit for bit, what is regenerated, the seams, the report, the viewer, and the refusals.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/run_troupe.h"
#include "core/npz.h"

namespace {

using troupe::testing::contains;
using troupe::testing::run_troupe;
namespace fs = std::filesystem;

class Edit : public ::testing::Test {
 protected:
  // A 5-s, 3-dancer dance of the golden test song, made once for all the tests.
  static void SetUpTestSuite() {
    root_ = (fs::temp_directory_path() / ("troupe_edit_" + std::to_string(::getpid()))).string();
    fs::remove_all(root_);
    fs::create_directories(root_);
    const auto r = run_troupe("--quiet generate " + std::string(TROUPE_SHARED_DIR) +
                              "/audio_golden_librosa092/mix.wav --dancers 3 --steps 5 --no-blend --out " + path("dance"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static std::string path(const std::string& name) { return root_ + "/" + name; }

  static troupe::testing::CommandRun edit(const std::string& from, const std::string& out, const std::string& options) {
    return run_troupe("--quiet edit " + path(from) + " --out " + path(out) + " --steps 4 --no-blend " + options);
  }
  static nlohmann::json report(const std::string& dir) {
    std::ifstream in(path(dir) + "/report.json");
    return nlohmann::json::parse(in);
  }
  static std::string root_;
};
std::string Edit::root_;

// One array of a motion.npz as (C, T, values per frame).
struct Frames {
  std::vector<size_t> shape;
  std::vector<double> data;
  size_t per_frame() const { return data.size() / (shape[0] * shape[1]); }
  const double* at(size_t dancer, size_t frame) const { return &data[(dancer * shape[1] + frame) * per_frame()]; }
};
Frames read_frames(const std::string& dir, const std::string& name) {
  const auto npz = troupe::read_npz(dir + "/motion.npz");
  const auto& a = npz.array(name);
  return {a.shape, a.data};
}

// Whether dancer d's frame t holds the same values in both, over [first, first + count) of its values.
bool same(const Frames& a, const Frames& b, size_t d, size_t t, size_t first = 0, size_t count = 0) {
  if (count == 0) count = a.per_frame();
  return std::equal(a.at(d, t) + first, a.at(d, t) + first + count, b.at(d, t) + first);
}

// The largest distance any joint moves between two frames, around frame t (t - 1 to t).
double joint_step(const Frames& joints, size_t t) {
  double largest = 0;
  for (size_t d = 0; d < joints.shape[0]; ++d) {
    for (size_t j = 0; j < 24; ++j) {
      double squared = 0;
      for (size_t k = 0; k < 3; ++k) squared += std::pow(joints.at(d, t)[3 * j + k] - joints.at(d, t - 1)[3 * j + k], 2);
      largest = std::max(largest, std::sqrt(squared));
    }
  }
  return largest;
}

double largest_step(const Frames& joints) {
  double largest = 0;
  for (size_t t = 1; t < joints.shape[1]; ++t) largest = std::max(largest, joint_step(joints, t));
  return largest;
}

TEST_F(Edit, KeepsWhatIsNotEditedBitForBitAndJoinsSeamlessly) {
  auto r = edit("dance", "one", "--dancers 1 --from 1s --to 3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto record = report("one")["edit"];
  EXPECT_EQ(record["dancers"], nlohmann::json::array({1}));
  const auto region = record["regenerated_frames"];
  const size_t r0 = region[0], r1 = region[1];
  EXPECT_EQ(r0, 30u - 8);  // 1 s minus the 0.25 s margin, at 30 fps
  EXPECT_EQ(r1, 90u + 8);
  for (const std::string name : {"poses", "trans", "joints", "contacts"}) {
    const auto before = read_frames(path("dance"), name), after = read_frames(path("one"), name);
    for (size_t d = 0; d < 3; ++d)
      for (size_t t = 0; t < before.shape[1]; ++t)
        if (d != 1 || t < r0 || t >= r1) ASSERT_TRUE(same(before, after, d, t)) << name << " dancer " << d << " frame " << t;
  }
  const auto before = read_frames(path("dance"), "poses"), after = read_frames(path("one"), "poses");
  EXPECT_FALSE(same(before, after, 1, 60));  // the span itself is new
  // Seamless: no joint jumps more at the region's edges than anywhere in the old dance.
  const auto joints = read_frames(path("one"), "joints");
  const double largest = largest_step(read_frames(path("dance"), "joints"));
  EXPECT_LE(joint_step(joints, r0), largest);
  EXPECT_LE(joint_step(joints, r1), largest);
  // The paths are the old ones, so is the spacing.
  EXPECT_EQ(report("one")["group"]["min_root_distance_m"], report("dance")["group"]["min_root_distance_m"]);
  // The viewer marks the regenerated span.
  std::ifstream viewer(path("one") + "/viewer.html");
  const std::string page((std::istreambuf_iterator<char>(viewer)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(contains(page, "\"edits\":[{\"dancers\":[1],\"end_frame\":98,\"first_frame\":22}]")) << "no edit spans";

  // An edit of the edit: the upper body of dancers 0 and 2 from 3 s; the legs stay bit for bit.
  r = edit("one", "two", "--dancers 0,2 --from 3 --parts upper --seed 9");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto edits = report("two")["edits"];
  ASSERT_EQ(edits.size(), 2u);
  EXPECT_EQ(edits[1]["parts"], "upper");
  const auto once = read_frames(path("one"), "poses"), twice = read_frames(path("two"), "poses");
  for (const size_t leg : {0, 1, 2, 4, 5, 7, 8, 10, 11})
    EXPECT_TRUE(same(once, twice, 0, 120, 3 * leg, 3)) << "joint " << leg;
  EXPECT_FALSE(same(once, twice, 0, 120, 3 * 16, 3));  // a shoulder is new
  EXPECT_TRUE(same(once, twice, 1, 120));              // dancer 1 is kept
}

TEST_F(Edit, AnotherSeedIsAnotherTake) {
  ASSERT_EQ(edit("dance", "seed3", "--from 2 --to 4 --seed 3").exit_code, 0);
  ASSERT_EQ(edit("dance", "seed4", "--from 2 --to 4 --seed 4").exit_code, 0);
  const auto a = read_frames(path("seed3"), "poses"), b = read_frames(path("seed4"), "poses");
  EXPECT_FALSE(same(a, b, 0, 90));
  EXPECT_TRUE(same(a, b, 0, 10));  // before the span both keep the old dance
}

// The largest floor step (m) of any dancer between frames t - 1 and t.
double floor_step(const Frames& trans, size_t t) {
  double largest = 0;
  for (size_t d = 0; d < trans.shape[0]; ++d)
    largest = std::max(largest, std::hypot(trans.at(d, t)[0] - trans.at(d, t - 1)[0], trans.at(d, t)[1] - trans.at(d, t - 1)[1]));
  return largest;
}

TEST_F(Edit, AFormationPlanGivesTheSpanNewPathsThatMeetTheKeptOnes) {
  const std::string plan = path("circle.json");
  std::ofstream(plan) << R"({"min_distance": 0.5, "keyframes": [{"time": 2.5, "formation": "circle", "spacing": 1.6}]})";
  const auto r = edit("dance", "circle", "--from 0.5 --to 4.5 --formation " + plan);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto record = report("circle")["edit"];
  EXPECT_EQ(record["formation"], plan);
  EXPECT_EQ(record["dancers"], nlohmann::json::array({0, 1, 2}));
  const auto before = read_frames(path("dance"), "trans"), after = read_frames(path("circle"), "trans");
  // Outside the span the floor paths are the old ones; inside they stand in the plan's circle.
  for (size_t d = 0; d < 3; ++d) {
    for (size_t t = 0; t < before.shape[1]; ++t)
      if (t < 15 || t >= 135) ASSERT_TRUE(same(before, after, d, t, 0, 2)) << "dancer " << d << " frame " << t;
  }
  // At 2.5 s the three stand on a circle whose nearest two are 1.6 m apart: an equilateral triangle.
  for (size_t a = 0; a < 3; ++a) {
    const size_t b = (a + 1) % 3;
    EXPECT_NEAR(std::hypot(after.at(a, 75)[0] - after.at(b, 75)[0], after.at(a, 75)[1] - after.at(b, 75)[1]), 1.6, 1e-6);
  }
  // No jump where the new paths meet the kept ones, and the spacing holds everywhere.
  const double top_step = 2.5 / 30 + 1e-9;  // the plan's top speed, per frame
  EXPECT_LE(floor_step(after, 15), top_step);
  EXPECT_LE(floor_step(after, 135), top_step);
  for (size_t t = 16; t < 135; ++t) EXPECT_LE(floor_step(after, t), top_step) << t;
  // Eased in and out: beside the seams the roots move as the kept ones did.
  EXPECT_NEAR(floor_step(after, 16), floor_step(before, 16), 0.005);
  EXPECT_NEAR(floor_step(after, 134), floor_step(before, 134), 0.005);
  EXPECT_GE(report("circle")["group"]["min_root_distance_m"].get<double>(), 0.5);
  // The body follows the new paths: its joints over the span are new.
  EXPECT_FALSE(same(read_frames(path("dance"), "joints"), read_frames(path("circle"), "joints"), 0, 75));
}

TEST_F(Edit, TrimThenExtendKeepsTheDanceAndContinuesIt) {
  // Trim: the first 4.5 s, motion and music, as they were.
  auto r = edit("dance", "short", "--trim --to 4.5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto full = read_frames(path("dance"), "poses"), cut = read_frames(path("short"), "poses");
  ASSERT_EQ(cut.shape[1], 135u);
  for (size_t d = 0; d < 3; ++d)
    for (size_t t = 0; t < 135; ++t) ASSERT_TRUE(same(full, cut, d, t)) << "dancer " << d << " frame " << t;
  EXPECT_EQ(report("short")["frames"], 135);
  EXPECT_TRUE(report("short")["edit"]["trimmed"].get<bool>());

  // Extend it by 0.4 s on the 5-s song: the kept 4.5 s (less the margin) stay, the rest is new.
  r = edit("short", "long", "--extend 0.4s --song " + std::string(TROUPE_SHARED_DIR) + "/audio_golden_librosa092/mix.wav");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto longer = read_frames(path("long"), "poses");
  ASSERT_EQ(longer.shape[1], 147u);
  // The music is the song up to the new end: 147 frames' worth of samples against the trim's 135.
  const auto data_bytes = [](const std::string& dir) { return fs::file_size(dir + "/music.wav") - 44; };
  EXPECT_EQ(data_bytes(path("long")) * 135, data_bytes(path("short")) * 147);
  for (size_t d = 0; d < 3; ++d)
    for (size_t t = 0; t < 135 - 8; ++t) ASSERT_TRUE(same(cut, longer, d, t)) << "dancer " << d << " frame " << t;
  const auto record = report("long")["edit"];
  EXPECT_DOUBLE_EQ(record["extended_s"].get<double>(), 0.4);
  EXPECT_EQ(report("long")["edits"].size(), 2u);  // the trim, then the extension
  const auto joints = read_frames(path("long"), "joints");
  const double largest = largest_step(read_frames(path("dance"), "joints"));
  EXPECT_LE(joint_step(joints, 127), largest);
  EXPECT_LE(joint_step(joints, 135), largest);
  const auto trans = read_frames(path("long"), "trans");
  EXPECT_LE(floor_step(trans, 135), 2.5 / 30);
  EXPECT_GE(report("long")["group"]["min_root_distance_m"].get<double>(), 0.5);
}

TEST_F(Edit, GenerateCanBeginInAGivenPose) {
  const auto r = run_troupe("--quiet generate " + std::string(TROUPE_SHARED_DIR) +
                            "/audio_golden_librosa092/mix.wav --dancers 2 --steps 4 --no-blend --no-foot-lock "
                            "--start-pose " + path("dance") + "/motion.npz --start-pose-frame 60 --out " + path("posed"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto source = read_frames(path("dance"), "poses"), posed = read_frames(path("posed"), "poses");
  for (size_t d = 0; d < 2; ++d)
    for (size_t k = 0; k < 72; ++k) EXPECT_NEAR(posed.at(d, 0)[k], source.at(0, 60)[k], 1e-4) << "dancer " << d << " value " << k;
  EXPECT_EQ(report("posed")["start_pose"]["frame"], 60);
}

TEST_F(Edit, RefusalsAreOneLineAndWriteNothing) {
  // Another model made the dance.
  fs::copy(path("dance"), path("foreign"), fs::copy_options::recursive);
  auto foreign = report("foreign");
  foreign["model"] = "someone-elses-model";
  std::ofstream(path("foreign") + "/report.json") << foreign.dump();
  fs::create_directories(path("empty"));
  std::ofstream(path("late.json")) << R"({"keyframes": [{"time": 3, "formation": "line"}]})";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"foreign --from 1", "was made with model \"someone-elses-model\""},
      {"dance --from 9", "--from 9 s is outside the dance (5 s)"},
      {"dance --to 12s", "--to 12 s is outside the dance"},
      {"dance --dancers 5", "--dancers 5: the dance has dancers 0 to 2"},
      {"dance --from 2 --to 2", "is empty"},
      {"dance --from bar:x", "--from \"bar:x\": expected seconds"},
      {"dance --parts arms", "--parts \"arms\": expected upper, lower or body"},
      {"empty", "not a Troupe output folder: report.json is missing"},
      {"dance --trim --to 3", "the trimmed dance would last 3 s, shorter than one 4-s window"},
      {"dance --trim --dancers 1 --to 4.5", "--trim only cuts the dance"},
      {"dance --extend 2", "--extend needs music for the new part"},
      {"dance --extend 2 --song " + std::string(TROUPE_SHARED_DIR) + "/audio_golden_librosa092/mix.wav",
       "--song lasts 5 s: extending the 5-s dance by 2 s needs a song at least 7 s long"},
      {"dance --formation " + path("late.json") + " --dancers 1",
       "--formation moves every dancer"},
      {"dance --from 1 --to 2 --formation " + path("late.json"), "a keyframe at 3 s is outside the span (1 s to 2 s)"},
      {"nowhere", "not a Troupe output folder (not a folder)"}};
  for (const auto& [arguments, message] : cases) {
    const auto r = run_troupe("--quiet edit " + path(arguments.substr(0, arguments.find(' '))) +
                              (arguments.find(' ') == std::string::npos ? "" : arguments.substr(arguments.find(' '))) +
                              " --no-blend --out " + path("refused"));
    EXPECT_EQ(r.exit_code, 1) << arguments << "\n" << r.output;
    EXPECT_TRUE(contains(r.output, message)) << arguments << "\n" << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(fs::exists(path("refused"))) << arguments;
  }
  const auto r = run_troupe("--quiet edit " + path("dance") + " --out " + path("dance") + " --from 1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.output, "--out must be a new folder")) << r.output;
}

}  // namespace
