// `troupe eval` as a user runs it: ground truth against itself, disturbed motion, per dancer
// count tables, and every kind of bad input ending in one error line and no report file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <nlohmann/json.hpp>

#include "common/box_body.h"
#include "common/run_troupe.h"
#include "core/npz.h"
#include "export/motion_file.h"

namespace {
namespace fs = std::filesystem;
using troupe::testing::contains;
using troupe::testing::run_troupe;

// A tiny Troupe-Synth dataset shared by the cases of one test process: 4 sequences of 6 s
// (180 frames), dancer counts used in turn (2, 3, 2, 3), splits train, val, test, train.
class EvalCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::temp_directory_path() / ("troupe_eval_cli_" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    fs::create_directories(*root_);
    const auto r = run_troupe("--quiet --threads 1 synth --out " + dataset() +
                              " --sequences 4 --dancers 2,3 --seconds 6 --seed 1 --sample-rate 22050");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }

  static std::string dataset() { return (*root_ / "synth").string(); }
  static std::string path(const std::string& name) { return (*root_ / name).string(); }

  static std::vector<fs::path> sequence_files() {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(fs::path(dataset()) / "motions_smpl")) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    return files;
  }

  // A folder of generate-style outputs, one per dataset sequence (named like it, so --music can
  // find the dataset's songs), with `jitter` metres of Gaussian noise on every joint.
  static std::string outputs_of_dataset(const std::string& name, double jitter) {
    const fs::path dir = path(name);
    torch::manual_seed(3);
    for (const auto& file : sequence_files()) {
      auto motion = troupe::exporting::read_motion_input(file.string());
      motion.joints = motion.joints + jitter * torch::randn_like(motion.joints);
      fs::create_directories(dir / file.stem());
      troupe::exporting::write_group_motion((dir / file.stem() / "motion.npz").string(), motion);
    }
    return dir.string();
  }

  static nlohmann::json eval_json(const std::string& args) {
    const auto r = run_troupe("--quiet --threads 1 eval " + args + " --json");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return r.exit_code == 0 ? nlohmann::json::parse(r.output) : nlohmann::json();
  }

  static fs::path* root_;
};
fs::path* EvalCli::root_ = nullptr;

const std::string kWholeDataset = " --generated-split all --reference-split all";

TEST_F(EvalCli, GroundTruthAgainstItselfIsAtZeroDistanceWithFiniteScores) {
  const auto report = eval_json("--generated " + dataset() + " --reference " + dataset() + kWholeDataset);
  ASSERT_FALSE(report.is_null());
  const auto& all = report["all"]["metrics"];
  // Identical sets: every Fréchet distance is 0 (up to rounding), whatever the features.
  for (const char* set : {"kinetic", "geometric", "gmr"}) EXPECT_NEAR(all[set]["fid"].get<double>(), 0.0, 1e-6) << set;
  // Scores of the motion itself are numbers (a NaN would be written as null).
  for (const char* pointer : {"/mmc", "/pfc", "/gmc", "/tif/unordered_pairs_per_frame", "/foot_skating/mean",
                              "/root_spacing/minimum_distance", "/freezing_rate", "/kinetic/div"}) {
    const auto& value = all[nlohmann::json::json_pointer(pointer)];
    ASSERT_TRUE(value.is_number()) << pointer << " = " << value;
    EXPECT_TRUE(std::isfinite(value.get<double>())) << pointer;
  }
  EXPECT_EQ(all["clips_with_music"].get<int>(), 4);
  // Troupe-Synth keeps its dancers at least 0.5 m apart (the synth default).
  EXPECT_GE(all["root_spacing"]["minimum_distance"].get<double>(), 0.5 - 1e-6);
  EXPECT_EQ(report["generated"]["kind"], "dataset");
  EXPECT_EQ(report["generated"]["clips"].get<int>(), 4);
}

TEST_F(EvalCli, EachDancerCountIsScoredAgainstTheSameCount) {
  const auto report = eval_json("--generated " + dataset() + " --reference " + dataset() + kWholeDataset);
  ASSERT_FALSE(report.is_null());
  for (const char* dancers : {"2", "3"}) {
    const auto& group = report["by_dancers"][dancers];
    ASSERT_TRUE(group.is_object()) << dancers;
    EXPECT_EQ(group["reference_dancers"], "same");
    EXPECT_EQ(group["counts"]["generated_clips"].get<int>(), 2);  // the counts are used in turn
    EXPECT_EQ(group["counts"]["reference_clips"].get<int>(), 2);
    EXPECT_NEAR(group["metrics"]["kinetic"]["fid"].get<double>(), 0.0, 1e-6);
  }
  EXPECT_EQ(report["by_dancers"].size(), 2u);
  EXPECT_TRUE(report["skipped_dancer_counts"].empty());
}

TEST_F(EvalCli, ReportCarriesTheProtocolAndItsConstants) {
  const auto report = eval_json("--generated " + dataset() + " --reference " + dataset() + kWholeDataset +
                                " --protocol gcd");
  ASSERT_FALSE(report.is_null());
  const auto& protocol = report["protocol"];
  EXPECT_EQ(protocol["name"], "gcd");
  EXPECT_EQ(protocol["clips"]["reference_split"], "val+test");
  EXPECT_EQ(protocol["kinetic"]["buggy_acceleration"], true);
  EXPECT_EQ(protocol["tif"]["capsules"].size(), 23u);  // one per SMPL bone
  EXPECT_EQ(report["generated"]["split"], "all");      // the option overrides the protocol's split
}

TEST_F(EvalCli, DefaultSplitIsTheProtocols) {
  // clean expects the test split, which holds one 6-s sequence here: one window is too few.
  const auto r = run_troupe("--quiet --threads 1 eval --generated " + dataset() + " --reference " + dataset());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.output, "troupe: error: " + dataset() +
                          ": 1 clip(s) give 1 scored window(s) under protocol 'clean'; evaluation needs at least 2\n");
}

TEST_F(EvalCli, JitteredJointsAreFarFromGroundTruthAndExactCopiesAreNot) {
  const auto exact = outputs_of_dataset("exact", 0.0);
  const auto jittered = outputs_of_dataset("jittered", 0.03);
  const std::string reference = " --reference " + dataset() + " --reference-split all --music " + dataset() + "/musics";
  const auto same = eval_json("--generated " + exact + reference);
  const auto noisy = eval_json("--generated " + jittered + reference);
  ASSERT_FALSE(same.is_null());
  ASSERT_FALSE(noisy.is_null());
  EXPECT_EQ(same["generated"]["kind"], "outputs");
  // motion.npz read back (float32) gives the dataset's own motion: distances stay near 0.
  EXPECT_NEAR(same["all"]["metrics"]["kinetic"]["fid"].get<double>(), 0.0, 1e-3);
  // 3 cm of noise per frame is ~1 m/s of extra joint speed at 30 fps: far outside the data.
  EXPECT_GT(noisy["all"]["metrics"]["kinetic"]["fid"].get<double>(), 10.0);
  EXPECT_GT(noisy["all"]["metrics"]["gmr"]["fid"].get<double>(), 10.0);
  EXPECT_EQ(noisy["all"]["metrics"]["clips_with_music"].get<int>(), 4);  // found through --music
}

TEST_F(EvalCli, TablesShowOneRowPerDancerCountAndTheConstants) {
  const auto r = run_troupe("--threads 1 eval --generated " + dataset() + " --reference " + dataset() + kWholeDataset);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* part : {"protocol clean:", "FID_k", "GMR", "TIF", "form_mean", "\nall ", "\n2 dancers ",
                           "\n3 dancers ", "protocol constants:", "  clips.chunk_frames = 150\n",
                           "  extras.close_distance = 0.55\n"})
    EXPECT_TRUE(contains(r.output, part)) << part << "\n" << r.output;
}

// Joints thrown metres about every frame are a million or more from the data: such cells are
// written in powers of ten, and every row of the table keeps the header's width.
TEST_F(EvalCli, HugeDistancesKeepTheTableAligned) {
  const auto wild = outputs_of_dataset("wild", 3.0);
  const auto r = run_troupe("--threads 1 eval --generated " + wild + " --reference " + dataset() + kWholeDataset);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "e+")) << r.output;
  std::istringstream lines(r.output);
  std::string line;
  size_t header_width = 0, rows = 0;
  while (std::getline(lines, line)) {
    if (contains(line, "FID_k")) header_width = line.size();
    if (header_width > 0 && (line.rfind("all ", 0) == 0 || contains(line, " dancers "))) {
      EXPECT_EQ(line.size(), header_width) << line;
      ++rows;
    }
    if (header_width > 0 && line.empty()) break;  // the first table only
  }
  EXPECT_EQ(rows, 3u) << r.output;  // all, 2 dancers, 3 dancers
}

TEST_F(EvalCli, WithoutAReferenceScoresWhatNeedsNoGroundTruth) {
  const auto exact = outputs_of_dataset("exact_alone", 0.0);
  const auto r = run_troupe("--threads 1 eval --generated " + exact + " --music " + dataset() + "/musics");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* part : {"MMC", "PFC", "skate_mps", "speed_med", "accel", "off_stage", "\nall ", "\n2 dancers "})
    EXPECT_TRUE(contains(r.output, part)) << part << "\n" << r.output;
  EXPECT_FALSE(contains(r.output, "FID_k")) << r.output;
  EXPECT_FALSE(contains(r.output, "reference:")) << r.output;
  const auto alone = eval_json("--generated " + exact + " --music " + dataset() + "/musics");
  const auto with_reference = eval_json("--generated " + exact + " --music " + dataset() + "/musics --reference " +
                                        dataset() + " --reference-split all");
  ASSERT_FALSE(alone.is_null());
  EXPECT_FALSE(alone.contains("reference"));
  EXPECT_EQ(alone["all"]["metrics"]["pfc"], with_reference["all"]["metrics"]["pfc"]);
  EXPECT_EQ(alone["all"]["metrics"]["floor_motion"], with_reference["all"]["metrics"]["floor_motion"]);
}

TEST_F(EvalCli, OutIsTheJsonReport) {
  const auto out = path("report.json");
  const auto r = run_troupe("--quiet --threads 1 eval --generated " + dataset() + " --reference " + dataset() +
                            kWholeDataset + " --json --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(out)), nlohmann::json::parse(r.output));
}

TEST_F(EvalCli, SmplModelMakesTifAMeshTest) {
  const auto model = path("bone_boxes.npz");
  troupe::testing::write_smpl_npz(model, troupe::testing::bone_box_body(0.06));
  const auto report = eval_json("--generated " + dataset() + " --reference " + dataset() + kWholeDataset +
                                " --smpl-model " + model);
  ASSERT_FALSE(report.is_null());
  const auto& tif = report["protocol"]["tif"];
  EXPECT_EQ(tif["smpl_model"], model);
  EXPECT_EQ(tif["triangles"], 23 * 12);
  // Troupe-Synth keeps pelvises 0.5 m apart; slim boxes of its dancers may touch, but rarely.
  const double mesh = report["all"]["metrics"]["tif"]["unordered_pairs_per_frame"].get<double>();
  EXPECT_GE(mesh, 0.0);
  EXPECT_LT(mesh, 0.2);
}

// Every bad input: exit code 1, one line naming the input and the problem, and an earlier
// report at --out left as it was.
class EvalCliErrors : public EvalCli {
 protected:
  void expect_error(const std::string& args, const std::string& message) {
    const auto out = path("kept_report.json");
    std::ofstream(out) << "earlier report\n";
    const auto r = run_troupe("--quiet --threads 1 eval " + args + " --out " + out);
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_EQ(r.output, "troupe: error: " + message + "\n");
    std::ifstream in(out);
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "earlier report\n");
  }
};

TEST_F(EvalCliErrors, MissingFolder) {
  const auto missing = path("no_such_folder");
  expect_error("--generated " + missing + " --reference " + dataset(), missing + ": not a directory");
}

TEST_F(EvalCliErrors, FolderWithoutMotion) {
  const auto empty = path("empty");
  fs::create_directories(empty);
  expect_error("--generated " + empty + " --reference " + dataset(),
               empty + ": holds no motion.npz, no output folders with one, no dataset (motions_smpl/) and no cache "
                       "(manifest.json)");
}

TEST_F(EvalCliErrors, NonFiniteJoint) {
  const auto dir = outputs_of_dataset("with_nan", 0.0);
  const auto file = (fs::path(dir) / sequence_files()[1].stem() / "motion.npz").string();
  // Rewrite the file member by member with one joint coordinate (dancer 0, frame 0) made NaN.
  const troupe::Npz npz = troupe::read_npz(file);
  troupe::NpzWriter writer;
  for (auto [name, array] : npz.arrays) {
    if (name == "joints") array.data[0] = std::numeric_limits<double>::quiet_NaN();
    writer.add(name, array);
  }
  for (const auto& [name, text] : npz.strings) writer.add_string(name, text);
  writer.write(file);
  expect_error("--generated " + dir + " --reference " + dataset() + " --reference-split all",
               file + ": key 'joints' holds a non-finite value at dancer 0, frame 0");
}

TEST_F(EvalCliErrors, UnknownProtocol) {
  expect_error("--generated " + dataset() + " --reference " + dataset() + " --protocol fancy",
               "protocol 'fancy': unknown (expected clean, gcd or bailando)");
}

TEST_F(EvalCliErrors, SplitTheDatasetDoesNotHave) {
  expect_error("--generated " + dataset() + " --reference " + dataset() + " --reference-split holdout",
               dataset() + ": no sequence in split 'holdout'");
}

TEST_F(EvalCliErrors, MusicFolderWithoutTheSong) {
  const auto dir = outputs_of_dataset("no_song", 0.0);
  const auto song = (fs::path(path("empty_music")) / (sequence_files()[0].stem().string() + ".wav")).string();
  fs::create_directories(path("empty_music"));
  expect_error("--generated " + dir + " --reference " + dataset() + " --music " + path("empty_music"),
               song + ": missing (the --music folder needs <clip name>.wav per clip)");
}

TEST_F(EvalCliErrors, SmplModelThatIsNotOne) {
  const auto model = path("v_template_only.npz");
  troupe::NpzWriter npz;
  const std::vector<float> vertex = {0, 0, 0};
  npz.add_float32("v_template", {1, 3}, vertex.data());
  npz.write(model);
  expect_error("--generated " + dataset() + " --reference " + dataset() + " --smpl-model " + model,
               model + ": has no array 'posedirs'");
}

}  // namespace
