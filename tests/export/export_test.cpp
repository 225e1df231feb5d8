#include "export/export.h"

#include <gtest/gtest.h>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "audio/wav_write.h"
#include "common/run_troupe.h"
#include "common/zip_members.h"
#include "core/error.h"
#include "core/npz.h"
#include "data/pickle.h"
#include "export/blender.h"
#include "export/bvh.h"
#include "export/motion_file.h"
#include "motion/up_axis.h"

namespace troupe::exporting {
namespace {

namespace fs = std::filesystem;

constexpr int64_t kDancers = 3, kFrames = 40;
constexpr double kFps = 30.0;
const std::string kPython = "/usr/bin/python3";

using troupe::testing::CommandRun;
using troupe::testing::contains;
using troupe::testing::run_command;

bool has_numpy() { return run_command(kPython + " -c 'import numpy'").exit_code == 0; }

// Unique per process and test: ctest runs the cases in parallel.
fs::path temp_dir(const std::string& what) {
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path dir =
      fs::temp_directory_path() / ("troupe_export_" + std::to_string(::getpid()) + "_" + test->name() + "_" + what);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Dancers turning, bending and travelling: every joint rotates about all three axes, so a wrong
// axis order or sign anywhere in a writer moves some joint by centimetres.
GroupMotion dance() {
  torch::manual_seed(9);
  const auto t = torch::arange(kFrames, torch::kFloat64).view({1, kFrames, 1, 1}) / kFps;
  const auto phase = torch::rand({kDancers, 1, 24, 3}, torch::kFloat64) * 6.28;
  const auto amplitude = torch::rand({kDancers, 1, 24, 3}, torch::kFloat64) * 0.8;
  auto poses = amplitude * torch::sin(2 * M_PI * t + phase);
  poses.select(2, 0).select(-1, 2).add_(torch::arange(kDancers, torch::kFloat64).view({kDancers, 1}) * 2.0);
  const auto s = t.view({1, kFrames, 1});
  auto trans = torch::cat(
      {torch::cos(s) + torch::arange(kDancers, torch::kFloat64).view({kDancers, 1, 1}),
       torch::sin(2 * s).expand({kDancers, kFrames, 1}), 0.9 + 0.05 * torch::sin(6 * s).expand({kDancers, kFrames, 1})},
      -1);
  return group_motion_from_smpl({poses, trans}, kFps);
}

std::string write_dance(const fs::path& dir) {
  const std::string path = (dir / "motion.npz").string();
  write_group_motion(path, dance());
  return path;
}

ExportOptions options_for(const std::string& format) {
  ExportOptions options;
  options.formats = formats_named(format);
  return options;
}

// check_exports.py, the reader that shares nothing with our writers, on a fresh export.
void expect_python_accepts(const std::string& format, const std::string& units = "m",
                           JointNaming names = JointNaming::kSmpl) {
  if (!has_numpy()) GTEST_SKIP() << "no NumPy in " << kPython;
  const fs::path dir = temp_dir("out");
  const std::string motion_path = write_dance(dir);
  ExportOptions options = options_for(format);
  options.bvh.units = units == "cm" ? LengthUnit::kCentimetres : LengthUnit::kMetres;
  options.bvh.names = names;
  export_motion(read_group_motion(motion_path), dir.string(), options);
  const CommandRun check = run_command(kPython + " " + TROUPE_EXPORT_TEST_DIR "/check_exports.py " + format + " " + motion_path +
                          " " + dir.string() + " motion " + units);
  EXPECT_EQ(check.exit_code, 0) << check.output;
  fs::remove_all(dir);
}

void expect_error(const std::function<void()>& action, const std::vector<std::string>& parts) {
  try {
    action();
    ADD_FAILURE() << "expected an error mentioning " << parts[0];
  } catch (const Error& e) {
    for (const std::string& part : parts) EXPECT_TRUE(contains(e.what(), part)) << e.what();
  }
}

// A motion.npz with `change` applied to its members before writing.
std::string write_altered(const fs::path& dir, const std::function<void(Npz&)>& change) {
  const std::string good = write_dance(dir);
  Npz npz = read_npz(good);
  change(npz);
  NpzWriter writer;
  for (const auto& [name, array] : npz.arrays) writer.add(name, array);
  for (const auto& [name, text] : npz.strings) writer.add_string(name, text);
  const std::string path = (dir / "altered.npz").string();
  writer.write(path);
  return path;
}

TEST(MotionFile, RoundTripsInFloat32) {
  const fs::path dir = temp_dir("rt");
  const GroupMotion original = dance();
  write_group_motion((dir / "m.npz").string(), original);
  const GroupMotion read = read_group_motion((dir / "m.npz").string());
  EXPECT_EQ(read.fps, kFps);
  EXPECT_TRUE(torch::allclose(read.smpl.poses, original.smpl.poses, 0, 1e-6));
  EXPECT_TRUE(torch::allclose(read.smpl.trans, original.smpl.trans, 0, 1e-6));
  EXPECT_TRUE(torch::allclose(read.joints, original.joints, 0, 1e-6));
  EXPECT_TRUE(torch::equal(read.contacts, original.contacts));
  fs::remove_all(dir);
}

TEST(MotionFile, ReadsWhatNumPyWrites) {
  if (!has_numpy()) GTEST_SKIP() << "no NumPy in " << kPython;
  const fs::path dir = temp_dir("np");
  const std::string path = (dir / "np.npz").string();
  const CommandRun made = run_command(kPython + " -c \"import numpy as np; np.savez('" + path +
                         "', poses=np.zeros((2, 5, 72), np.float32), trans=np.ones((2, 5, 3), np.float32), "
                         "joints=np.zeros((2, 5, 24, 3), np.float32), contacts=np.zeros((2, 5, 4), np.float32), "
                         "fps=30, up='z')\"");
  ASSERT_EQ(made.exit_code, 0) << made.output;
  const GroupMotion m = read_group_motion(path);
  EXPECT_EQ(m.dancers(), 2);
  EXPECT_EQ(m.frames(), 5);
  EXPECT_EQ(m.fps, 30.0);
  fs::remove_all(dir);
}

TEST(MotionFile, BadFilesAreRefusedNamingTheFileAndTheKey) {
  const fs::path dir = temp_dir("bad");
  const std::string nan = write_altered(dir, [](Npz& npz) { npz.arrays["poses"].data[72 * kFrames + 5] = NAN; });
  expect_error([&] { read_group_motion(nan); }, {nan, "'poses'", "non-finite", "dancer 1, frame 0"});
  const std::string missing = write_altered(dir, [](Npz& npz) { npz.arrays.erase("trans"); });
  expect_error([&] { read_group_motion(missing); }, {missing, "'trans'"});
  const std::string shape = write_altered(dir, [](Npz& npz) { npz.arrays["joints"].shape = {kDancers, kFrames, 72}; });
  expect_error([&] { read_group_motion(shape); }, {shape, "'joints'", "shape"});
  const std::string up = write_altered(dir, [](Npz& npz) { npz.strings["up"] = "y"; });
  expect_error([&] { read_group_motion(up); }, {up, "'up'"});
  const std::string fps = write_altered(dir, [](Npz& npz) { npz.arrays["fps"].data = {0.0}; });
  expect_error([&] { read_group_motion(fps); }, {fps, "'fps'"});
  fs::remove_all(dir);
}

TEST(Export, BvhMatchesOurForwardKinematicsInCPython) { expect_python_accepts("bvh"); }
TEST(Export, BvhInCentimetresWithMixamoNames) { expect_python_accepts("bvh", "cm", JointNaming::kMixamo); }
TEST(Export, GlbMatchesOurForwardKinematicsInCPython) { expect_python_accepts("glb"); }
TEST(Export, SmplPicklesLoadInCPython) { expect_python_accepts("smpl-pkl"); }
TEST(Export, AmassNpzLoadsInNumPy) { expect_python_accepts("amass-npz"); }
TEST(Export, SmplxNpzHoldsWhatTheSmplxAddonReads) { expect_python_accepts("smplx-npz"); }
TEST(Export, TrajectoriesReadBack) { expect_python_accepts("csv"); }

TEST(Export, BvhHeaderSaysWhatTheIssueAsks) {
  BvhOptions options;
  options.names = JointNaming::kMixamo;
  const std::string text = bvh_text(dance(), 0, options);
  EXPECT_TRUE(contains(text,
                       "ROOT Hips\n{\n  OFFSET 0.000000 0.000000 0.000000\n  CHANNELS 6 Xposition Yposition "
                       "Zposition Zrotation Yrotation Xrotation\n"))
      << text.substr(0, 300);
  EXPECT_TRUE(contains(text, "JOINT LeftUpLeg"));
  EXPECT_TRUE(contains(text, "Frames: 40\nFrame Time: 0.0333333333\n"));
  EXPECT_EQ(joint_names(JointNaming::kSmpl)[23], "right_hand");
}

TEST(Export, AssimpLoadsEveryBvh) {
  if (run_command("command -v assimp").exit_code != 0) GTEST_SKIP() << "no assimp (Debian assimp-utils)";
  const fs::path dir = temp_dir("assimp");
  export_motion(dance(), dir.string(), options_for("bvh"));
  const CommandRun info = run_command("assimp info " + (dir / "motion_dancer2.bvh").string());
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_TRUE(contains(info.output, "Animation Channels: 24")) << info.output;  // one per joint
  EXPECT_TRUE(contains(info.output, "Nodes:              29")) << info.output;  // and 5 End Sites
  fs::remove_all(dir);
}

TEST(Export, GlbPassesTheKhronosValidator) {
  const fs::path dir = temp_dir("validator");
  export_motion(dance(), dir.string(), options_for("glb"));
  const CommandRun report = run_command(std::string("bash ") + TROUPE_EXPORT_TEST_DIR "/validate_glb.sh " TROUPE_TOOLS_DIR " " +
                           (dir / "motion.glb").string());
  if (report.exit_code == 77) GTEST_SKIP() << report.output;
  EXPECT_EQ(report.exit_code, 0) << report.output;
  fs::remove_all(dir);
}

TEST(Export, AistppPickleRoundTripsThroughOurReader) {
  const fs::path dir = temp_dir("pkl");
  const GroupMotion motion = dance();
  export_motion(motion, dir.string(), options_for("smpl-pkl"));
  const data::PickleValue pkl = data::read_pickle((dir / "motion_dancer1.pkl").string());
  const NpyArray& poses = pkl.at("smpl_poses").as_array();
  ASSERT_EQ(poses.shape, (std::vector<size_t>{kFrames, 72}));
  const auto read = torch::tensor(poses.data, torch::kFloat64).view({1, kFrames, 24, 3});
  const NpyArray& trans = pkl.at("smpl_trans").as_array();
  const auto read_trans = torch::tensor(trans.data, torch::kFloat64).view({1, kFrames, 3});
  const motion::SmplMotion zup = motion::yup_to_zup({read, read_trans});
  EXPECT_TRUE(torch::allclose(zup.trans[0], motion.smpl.trans[1], 0, 1e-6));
  // Axis-angle vectors are unique up to 2π; compare the joints they produce instead.
  const GroupMotion back = group_motion_from_smpl(zup, kFps);
  EXPECT_LE((back.joints[0] - motion.joints[1]).abs().max().item<double>(), 1e-5);
  EXPECT_EQ(pkl.at("smpl_scaling").as_array().data, std::vector<double>{1.0});
  fs::remove_all(dir);
}

TEST(Export, AllWritesEveryFileAndTheSidecarWav) {
  const fs::path dir = temp_dir("all");
  const std::string song = (dir / "song.wav").string();
  audio::write_wav_pcm16(song, std::vector<float>(static_cast<size_t>(kFrames / kFps * 8000), 0.1f), 8000);
  ExportOptions options = options_for("all");
  options.name = "duet";
  options.audio_path = song;
  const auto files = export_motion(dance(), (dir / "out").string(), options);
  const bool blender = blender_available();
  EXPECT_EQ(files.size(), 2 + 4 * kDancers + 1 + 2 + (blender ? 2 : 0));
  for (const char* name : {"duet.glb", "duet.wav", "duet_dancer2.bvh", "duet_dancer0.pkl", "duet_dancer1_amass.npz",
                           "duet_dancer2_smplx.npz", "duet.npz", "duet_trajectories.csv", "duet_trajectories.json"})
    EXPECT_TRUE(fs::exists(dir / "out" / name)) << name;
  for (const char* name : {"duet.blend", "duet.fbx"}) EXPECT_EQ(fs::exists(dir / "out" / name), blender) << name;
  EXPECT_EQ(fs::file_size(dir / "out" / "duet.wav"), fs::file_size(song));
  EXPECT_FALSE(fs::exists(dir / "out.partial"));
  fs::remove_all(dir);
}

TEST(Export, MismatchedAudioIsRefusedAndNothingIsWritten) {
  const fs::path dir = temp_dir("audio");
  const std::string song = (dir / "long.wav").string();
  audio::write_wav_pcm16(song, std::vector<float>(8000 * 10, 0.1f), 8000);
  ExportOptions options = options_for("all");
  options.audio_path = song;
  expect_error([&] { export_motion(dance(), (dir / "out").string(), options); }, {song, "lasts"});
  EXPECT_FALSE(fs::exists(dir / "out"));
  EXPECT_FALSE(fs::exists(dir / "out.partial"));
  fs::remove_all(dir);
}

TEST(Export, AnUnwritableDestinationIsAnErrorNamingIt) {
  const fs::path dir = temp_dir("unwritable");
  std::ofstream(dir / "a_file") << "not a folder";
  const std::string out = (dir / "a_file" / "out").string();
  expect_error([&] { export_motion(dance(), out, options_for("all")); }, {out});
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  fs::remove_all(dir);
}

// A stand-in `blender` that fails as Blender does on a Python exception: the error names the
// file and Blender's reason in one line, and nothing is left behind.
TEST(Export, AFailingBlenderIsOneErrorWithItsReasonAndLeavesNothing) {
  const fs::path dir = temp_dir("failing_blender");
  fs::create_directories(dir / "bin");
  std::ofstream(dir / "bin" / "blender") << "#!/bin/sh\necho 'Traceback (most recent call last):'\n"
                                            "echo 'ValueError: no scene to save'\necho\n"
                                            "echo \"Error: script failed, file: 'x.py', exiting.\"\nexit 1\n";
  fs::permissions(dir / "bin" / "blender", fs::perms::owner_all);
  const std::string path = std::getenv("PATH");
  ::setenv("PATH", ((dir / "bin").string() + ":" + path).c_str(), 1);
  const fs::path out = dir / "out";
  expect_error([&] { export_motion(dance(), out.string(), options_for("blend")); },
               {(dir / "out.partial" / "motion.blend").string(), "Blender", "failed: ValueError: no scene to save"});
  ::setenv("PATH", path.c_str(), 1);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(dir / "out.partial"));
  fs::remove_all(dir);
}

TEST(Export, UnknownFormatNamesAreRefused) {
  expect_error([] { formats_named("obj"); }, {"'obj'", "glb", "smplx-npz", "blend", "fbx"});
  EXPECT_EQ(formats_named("all").size(), blender_available() ? 9u : 7u);
}

TEST(ExportCommand, ExportsAMotionFileAndReportsBadInputInOneLine) {
  const fs::path dir = temp_dir("cli");
  const std::string motion_path = write_dance(dir);
  const std::string troupe = TROUPE_BINARY;
  const CommandRun ok = run_command(troupe + " export " + motion_path + " --to bvh --units cm --out " + (dir / "out").string());
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_TRUE(fs::exists(dir / "out" / "motion_dancer0.bvh"));
  const std::string nan = write_altered(dir, [](Npz& npz) { npz.arrays["trans"].data[7] = NAN; });
  const CommandRun bad = run_command(troupe + " export " + nan + " --to glb --out " + (dir / "bad").string());
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_TRUE(contains(bad.output, nan + ": key 'trans' holds a non-finite value")) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad"));
  fs::remove_all(dir);
}

// The hostile battery's motion files: each is one line naming the file, exit 1, and no output.
void expect_export_and_view_refuse(const fs::path& dir, const std::string& motion, const std::string& problem) {
  const std::string troupe = TROUPE_BINARY;
  for (const std::string& command : {troupe + " export " + motion + " --to glb --out " + (dir / "out").string(),
                                     troupe + " view --no-open " + motion}) {
    const CommandRun r = run_command(command);
    EXPECT_EQ(r.exit_code, 1) << command << "\n" << r.output;
    EXPECT_EQ(r.output.rfind("troupe: error: " + motion, 0), 0u) << r.output;
    EXPECT_TRUE(contains(r.output, problem)) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
  EXPECT_FALSE(fs::exists(dir / "viewer.html"));
}

// A poses.npy whose header declares 1.15 GB, past read_npz's 1 GiB: refused from the header
// alone, before anything is inflated (the battery's bomb was read in full, then bad_alloc).
TEST(ExportCommand, AMotionFileDeclaringMoreThanTheLimitIsRefusedUnread) {
  const fs::path dir = temp_dir("bomb");
  const std::string bomb = (dir / "motion.npz").string();
  troupe::testing::write_zip(bomb, {{"poses.npy", npy_bytes("<f4", {1, 4000000, 72}, std::string(1 << 20, '\0'))}}, true);
  expect_export_and_view_refuse(dir, bomb, "member \"poses.npy\": its npy header declares 1152000000 bytes");
  fs::remove_all(dir);
}

// fps 1e-320 made GLB times [0, inf, ...] and BVH "Frame Time: inf"; 1e308 made every time 0.
TEST(ExportCommand, FrameRatesOutsideOneToAThousandAreRefused) {
  for (const double fps : {1e-320, 1e308, 0.5, 1001.0}) {
    const fs::path dir = temp_dir("fps");
    const std::string motion = write_altered(dir, [&](Npz& npz) { npz.arrays["fps"].data = {fps}; });
    expect_export_and_view_refuse(dir, motion, "key 'fps': fps is ");
    fs::remove_all(dir);
  }
  GroupMotion fast = dance();
  fast.fps = 1e308;
  const fs::path dir = temp_dir("fps_write");
  expect_error([&] { write_group_motion((dir / "m.npz").string(), fast); }, {"m.npz", "fps is 1e+308, expected 1 to 1000"});
  EXPECT_FALSE(fs::exists(dir / "m.npz"));
  fs::remove_all(dir);
}

// What a user without Blender sees: asking for its files is one line naming the package; `all`
// leaves them out and writes the rest.
TEST(ExportCommand, WithoutBlenderBlendAndFbxAreOneClearErrorAndAllWorks) {
  const fs::path dir = temp_dir("noblender");
  const std::string motion_path = write_dance(dir);
  const std::string troupe = std::string("env PATH=") + (dir / "empty").string() + " " + TROUPE_BINARY;
  for (const char* format : {"blend", "fbx"}) {
    const CommandRun refused = run_command(troupe + " export " + motion_path + " --to " + format + " --out " +
                                           (dir / "out").string());
    EXPECT_EQ(refused.exit_code, 1) << refused.output;
    EXPECT_TRUE(contains(refused.output, std::string("--to ") + format + ": needs Blender")) << refused.output;
    EXPECT_TRUE(contains(refused.output, "apt-get install blender")) << refused.output;
    EXPECT_EQ(std::count(refused.output.begin(), refused.output.end(), '\n'), 1) << refused.output;
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
  const CommandRun all = run_command(troupe + " --quiet export " + motion_path + " --out " + (dir / "out").string());
  EXPECT_EQ(all.exit_code, 0) << all.output;
  EXPECT_TRUE(fs::exists(dir / "out" / "motion_dancer0_smplx.npz"));
  EXPECT_FALSE(fs::exists(dir / "out" / "motion.blend"));
  EXPECT_FALSE(fs::exists(dir / "out" / "motion.fbx"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace troupe::exporting
