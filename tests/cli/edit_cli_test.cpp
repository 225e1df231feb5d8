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

TEST_F(Edit, RefusalsAreOneLineAndWriteNothing) {
  // Another model made the dance.
  fs::copy(path("dance"), path("foreign"), fs::copy_options::recursive);
  auto foreign = report("foreign");
  foreign["model"] = "someone-elses-model";
  std::ofstream(path("foreign") + "/report.json") << foreign.dump();
  fs::create_directories(path("empty"));
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"foreign --from 1", "was made with model \"someone-elses-model\""},
      {"dance --from 9", "--from 9 s is outside the dance (5 s)"},
      {"dance --to 12s", "--to 12 s is outside the dance"},
      {"dance --dancers 5", "--dancers 5: the dance has dancers 0 to 2"},
      {"dance --from 2 --to 2", "is empty"},
      {"dance --from bar:x", "--from \"bar:x\": expected seconds"},
      {"dance --parts arms", "--parts \"arms\": expected upper, lower or body"},
      {"empty", "not a Troupe output folder: report.json is missing"},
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
