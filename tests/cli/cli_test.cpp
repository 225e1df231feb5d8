#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "common/run_troupe.h"
#include "core/npy.h"
#include "core/npz.h"

namespace {

using troupe::testing::contains;
using troupe::testing::run_command;
using troupe::testing::run_troupe;

TEST(Cli, HelpListsTheSubcommands) {
  const auto r = run_troupe("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_TRUE(contains(r.output, "inspect")) << r.output;
  EXPECT_TRUE(contains(r.output, "skeleton")) << r.output;
  EXPECT_TRUE(contains(r.output, "model")) << r.output;
  EXPECT_TRUE(contains(r.output, "--threads")) << r.output;
}

TEST(Cli, SubcommandHelp) {
  const auto r = run_troupe("inspect --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_TRUE(contains(r.output, "--json")) << r.output;
}

TEST(Cli, Version) {
  const auto r = run_troupe("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_TRUE(contains(r.output, "troupe 0.")) << r.output;
}

TEST(Cli, UnknownSubcommandIsAnError) {
  const auto r = run_troupe("dance-please");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(contains(r.output, "dance-please")) << r.output;
}

TEST(Cli, MissingFileIsOneClearLine) {
  const auto r = run_troupe("inspect /no/such/file.npy");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "troupe: error: /no/such/file.npy: cannot open (missing or unreadable)\n");
}

TEST(Cli, SkeletonJsonHasTheSmplHierarchy) {
  const auto r = run_troupe("skeleton --json");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_TRUE(contains(r.output, "\"left_ankle\"")) << r.output;
  EXPECT_TRUE(contains(r.output, "\"parent\": 21")) << r.output;
}

TEST(Cli, InspectReportsShapeOfAnArray) {
  const auto r = run_troupe(std::string("inspect --json ") + TROUPE_TEST_DATA + "/savgol/input.npy");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "\"shape\": [\n    64\n  ]")) << r.output;
}

}  // namespace

namespace {

TEST(Cli, ModelInfoParameterCountMatchesTheHandCount) {
  // docs/tcdiff.md derives 54,789,957 parameters for the paper config with C = 5 (35-d music).
  const auto r = run_troupe("model info --config paper --dancers 5 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "\"total\": 54789957")) << r.output;
  EXPECT_TRUE(contains(r.output, "\"fusion_projection\": 6296064")) << r.output;
  EXPECT_TRUE(contains(r.output, "\"footwork_adaptor (in the transformer)\": 1277614")) << r.output;
}

TEST(Cli, ModelInfoRejectsAnUnknownConfig) {
  const auto r = run_troupe("model info --config huge");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.output, "unknown model config 'huge'")) << r.output;
}

}  // namespace

namespace {

std::string golden_wav(const std::string& name) {
  return std::string(TROUPE_SHARED_DIR) + "/audio_golden_librosa092/" + name + ".wav";
}

std::string temp_path(const std::string& name) { return (std::filesystem::temp_directory_path() / name).string(); }

// --device is checked before anything runs: a name that is no device, and a GPU that is not
// there (no CUDA in this build, or fewer than 100 GPUs). One line, exit 1.
TEST(Cli, DeviceErrorsAreOneClearLine) {
  const auto out = temp_path("troupe_cli_device_" + std::to_string(::getpid()));
  for (const std::string& command : {"generate " + golden_wav("mix") + " --dancers 2 --out " + out,
                                     "trajectories " + golden_wav("mix") + " --dancers 2 --out " + out + ".json",
                                     "train motion --data /nonexistent --config tiny --out " + out}) {
    auto r = run_troupe(command + " --device tpu");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_TRUE(contains(r.output, "troupe: error: --device 'tpu': expected cpu, cuda or cuda:N")) << r.output;
    r = run_troupe(command + " --device cuda:99");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_TRUE(contains(r.output, "troupe: error: --device 'cuda:99': ")) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << command;
  }
}

TEST(Cli, FeaturesWritesOneRowPerFrameForTheWholeFile) {
  // 5 s at 15360 Hz with hop 512: 1 + floor(76800 / 512) = 151 frames of 35 features.
  const auto out = temp_path("troupe_cli_features.npy");
  std::filesystem::remove(out);
  const auto r = run_troupe("features " + golden_wav("mix") + " --set edge35 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto a = troupe::read_npy(out);
  EXPECT_EQ(a.shape, (std::vector<size_t>{151, 35}));
  std::filesystem::remove(out);
}

TEST(Cli, BeatsOfA120BpmClickTrain) {
  // librosa 0.9.2 on the same file (the golden manifest): 120 BPM, beats at these 30-fps frames.
  const auto r = run_troupe("beats --json " + golden_wav("click120"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["tempo_bpm"].get<double>(), 120.0);
  EXPECT_EQ(j["beat_frames"].get<std::vector<int>>(), (std::vector<int>{8, 23, 38, 53, 68, 83, 98, 113, 128}));
  EXPECT_NEAR(j["beat_times_s"][0].get<double>(), 8.0 / 30.0, 1e-12);
}

TEST(Cli, NonAudioInputIsOneErrorLineAndNoOutputFile) {
  const auto bogus = temp_path("troupe_cli_not_audio.wav");
  std::ofstream(bogus) << "this is not audio";
  const auto out = temp_path("troupe_cli_bogus.npy");
  std::filesystem::remove(out);
  const auto r = run_troupe("features " + bogus + " --set edge35 --out " + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.output, "troupe: error: " + bogus)) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
  std::filesystem::remove(bogus);
}

}  // namespace

namespace {

// The data path a researcher takes: write Troupe-Synth, summarize it, prepare a cache, and
// prepare again (nothing to do).
TEST(Cli, SynthThenDataInfoThenPrepare) {
  const auto dir = temp_path("troupe_cli_synth_" + std::to_string(::getpid()));
  const auto cache = dir + "_cache";
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(cache);
  auto r = run_troupe("--quiet --threads 2 synth --out " + dir + " --sequences 3 --dancers 2,4 --seconds 6 --seed 5 --sample-rate 22050");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  r = run_troupe("data info " + dir + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto info = nlohmann::json::parse(r.output);
  EXPECT_EQ(info["sequences"].get<int>(), 3);
  EXPECT_EQ(info["frames"].get<int>(), 3 * 180);
  EXPECT_EQ(info["dancer_counts"]["2"].get<int>(), 2);  // counts are used in turn: 2, 4, 2
  EXPECT_EQ(info["dancer_counts"]["4"].get<int>(), 1);
  EXPECT_EQ(info["splits"]["train"]["sequences"].get<int>(), 1);
  EXPECT_EQ(info["splits"]["val"]["sequences"].get<int>(), 1);

  r = run_troupe("--threads 2 data prepare " + dir + " --out " + cache + " --window 60 --stride 30");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "windows: test 5 train 5 val 5")) << r.output;  // 6 s: starts 0, 1, 2, 3, 4 s
  r = run_troupe("data prepare " + dir + " --out " + cache + " --window 60 --stride 30");
  EXPECT_TRUE(contains(r.output, "is up to date")) << r.output;
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(cache);
}

TEST(Cli, DataErrorsAreOneLineNamingTheInput) {
  const auto missing = temp_path("troupe_cli_no_such_dataset");
  auto r = run_troupe("data info " + missing);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.output, "troupe: error: " + missing + ": not a directory")) << r.output;
  r = run_troupe("synth --out " + missing + " --dancers 0");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_FALSE(std::filesystem::exists(missing));
}

}  // namespace

namespace {

// The README's main job: the demo writes a whole output folder with the bundled model.
TEST(Cli, DemoWritesAFourDancerDanceWithItsReport) {
  const auto out = temp_path("troupe_cli_demo_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  const auto r = run_troupe("--threads 2 demo --out " + out + " --steps 4 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto report = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  EXPECT_EQ(report["dancers"].get<int>(), 4);
  EXPECT_EQ(report["frames"].get<int>(), 24 * 30);
  EXPECT_EQ(report["trajectory_source"].get<std::string>(), "plan");
  EXPECT_GE(report["group"]["min_root_distance_m"].get<double>(), 0.5);
  for (const char* file : {"motion.npz", "music.wav", "viewer.html", "report.json", "trajectories.json"}) {
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(out) / file)) << file;
  }
  // The Blender files come with the dance exactly when Blender is installed.
  const bool blender = run_command("command -v blender").exit_code == 0;
  for (const char* file : {"exports/dance.blend", "exports/dance.fbx"})
    EXPECT_EQ(std::filesystem::exists(std::filesystem::path(out) / file), blender) << file;
  std::filesystem::remove_all(out);
}

// The battery of hostile plans: each is refused in one line that starts with the plan's path,
// and nothing is written.
TEST(Cli, HostilePlansAreOneLineNamingThePlan) {
  const auto out = temp_path("troupe_cli_hostile_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  const auto plan = temp_path("troupe_cli_hostile_plan_" + std::to_string(::getpid()) + ".json");
  const auto expect_refused = [&](const std::string& path, const std::string& problem) {
    const auto r = run_troupe("generate " + golden_wav("mix") + " --dancers 3 --formation " + path + " --out " + out);
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_TRUE(contains(r.output, "troupe: error: " + path + ": ")) << r.output;
    EXPECT_TRUE(contains(r.output, problem)) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out));
  };
  const auto write_plan = [&](const std::string& text) { std::ofstream(plan) << text; };
  write_plan(R"({"max_speed": 0, "keyframes": [{"time": 0, "formation": "line"}]})");
  expect_refused(plan, "\"max_speed\" is 0 m/s");
  write_plan(R"({"min_distance": -1, "keyframes": [{"time": 0, "formation": "line"}]})");
  expect_refused(plan, "\"min_distance\" is -1 m");
  write_plan(R"({"keyframes": [{"time": 1e999, "formation": "line"}]})");
  expect_refused(plan, "not valid JSON");
  write_plan("");
  expect_refused(plan, "not valid JSON");
  // On the stage and well-formed, but no dancer runs 20 m/s: the planner's refusal names the file.
  write_plan(R"({"keyframes": [{"time": 0, "positions": [[-5, 0], [0, 0], [5, 0]]},
                               {"time": 0.5, "positions": [[5, 0], [0, 2], [-5, 0]]}]})");
  expect_refused(plan, "keyframe 1");
  std::filesystem::remove(plan);
  const auto dir = plan + ".d";
  std::filesystem::create_directories(dir);
  expect_refused(dir, "is a directory");
  std::filesystem::remove(dir);
}

// libmpg123 has its own say about a text file named .mp3; the user sees only ours.
TEST(Cli, TextNamedMp3IsOurOneLine) {
  const auto bogus = temp_path("troupe_cli_text_" + std::to_string(::getpid()) + ".mp3");
  std::ofstream text(bogus);
  for (int i = 0; i < 50; ++i) text << "hello, this is text and not audio\n";
  text.close();
  const auto r = run_troupe("features " + bogus + " --set edge35 --out " + temp_path("troupe_cli_text.npy"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "troupe: error: " + bogus + ": not a decodable audio file (unknown format or corrupt data)\n");
  std::filesystem::remove(bogus);
}

// A model folder whose model.json is a directory: one line naming it, not a stream exception.
TEST(Cli, AModelJsonThatIsADirectoryIsNamed) {
  const auto model = temp_path("troupe_cli_dir_model_" + std::to_string(::getpid()));
  std::filesystem::create_directories(model + "/model.json");
  const auto r = run_troupe("generate " + golden_wav("mix") + " --dancers 2 --model " + model + " --out " + model + "/out");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.output, "troupe: error: " + model + "/model.json: is a directory, expected a model description (JSON)\n");
  std::filesystem::remove_all(model);
}

// A model folder's network file cut short (a broken download): one line naming it, a failing
// exit and no output.
TEST(Cli, ATruncatedModelFileIsOneLine) {
  const auto model = temp_path("troupe_cli_truncated_model_" + std::to_string(::getpid()));
  std::filesystem::remove_all(model);
  std::filesystem::copy(TROUPE_TEST_DATA "/../../models/troupe-synth-v3", model);
  std::filesystem::resize_file(model + "/denoiser.npz", std::filesystem::file_size(model + "/denoiser.npz") / 3);
  const auto r = run_troupe("generate " + golden_wav("mix") + " --dancers 2 --model " + model + " --out " + model + "/out");
  EXPECT_EQ(r.exit_code, 1) << r.output;  // an input error, not an internal one
  EXPECT_TRUE(contains(r.output, "troupe: error: " + model + "/denoiser.npz: ")) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(std::filesystem::exists(model + "/out"));
  std::filesystem::remove_all(model);
}

TEST(Cli, GenerateErrorsNameTheProblemAndWriteNothing) {
  const auto out = temp_path("troupe_cli_generate_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  auto r = run_troupe("generate " + golden_wav("mix") + " --dancers 40 --out " + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "dancers, not 40")) << r.output;
  const auto plan = temp_path("troupe_cli_bad_plan.json");
  std::ofstream(plan) << R"({"keyframes": [{"time": 0, "formation": "blob"}]})";
  r = run_troupe("generate " + golden_wav("mix") + " --dancers 3 --formation " + plan + " --out " + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "troupe: error: " + plan)) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(out + ".partial"));
  std::filesystem::remove(plan);
}

}  // namespace

namespace {

// Stage 1 alone: the navigator's paths for a whole song, as JSON or CSV, held to the limits.
TEST(Cli, TrajectoriesWritesEveryDancersPathWithinTheLimits) {
  const auto out = temp_path("troupe_cli_trajectories_" + std::to_string(::getpid()) + ".json");
  std::filesystem::remove(out);
  auto r = run_troupe("--threads 1 trajectories " + golden_wav("mix") + " --dancers 3 --min-distance 0.8 --out " + out +
                      " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto summary = nlohmann::json::parse(r.output);
  EXPECT_GE(summary["min_root_distance_m"].get<double>(), 0.8 - 1e-4);
  EXPECT_LE(summary["max_speed_mps"].get<double>(), 2.5 + 1e-4);
  std::ifstream file(out);
  const auto paths = nlohmann::json::parse(file);
  EXPECT_EQ(paths["dancers"].size(), 3u);
  EXPECT_EQ(paths["frames"].get<int>(), 150);  // the 5-s golden mix at 30 fps
  EXPECT_EQ(paths["dancers"][2]["x"].size(), 150u);
  std::filesystem::remove(out);

  r = run_troupe("trajectories " + golden_wav("mix") + " --dancers 3 --out " + temp_path("paths.txt"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "must end in .json or .csv")) << r.output;
  EXPECT_FALSE(std::filesystem::exists(temp_path("paths.txt")));
}

}  // namespace

namespace {

// A researcher's own model: two tiny training runs packed into a model folder that generate
// loads, with its id in the report and its dancer range enforced.
TEST(Cli, TrainPackAndGenerateWithOnesOwnModel) {
  const auto dir = temp_path("troupe_cli_pack_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const auto in = [&](const std::string& name) { return dir + "/" + name; };
  for (const std::string& step :
       {"synth --out " + in("synth") + " --sequences 3 --dancers 2,4 --seconds 6 --seed 5 --sample-rate 22050",
        "data prepare " + in("synth") + " --out " + in("cache") + " --window 60 --stride 30",
        "train dbn --data " + in("cache") + " --config tiny --out " + in("dbn") + " --steps 2",
        "train motion --data " + in("cache") + " --config tiny --out " + in("motion") + " --steps 2",
        "model pack --dbn " + in("dbn/checkpoint.pt") + " --motion " + in("motion/checkpoint.pt") + " --out " +
            in("model") + " --id tiny-test"}) {
    const auto r = run_troupe("--quiet --threads 1 " + step);
    ASSERT_EQ(r.exit_code, 0) << step << "\n" << r.output;
  }
  std::ifstream card(in("model/model.json"));
  EXPECT_EQ(nlohmann::json::parse(card)["id"].get<std::string>(), "tiny-test");
  // A Table 3 variant: the run's config records the part taken out.
  auto r = run_troupe("--quiet --threads 1 train motion --data " + in("cache") + " --config tiny --out " + in("ablated") +
                      " --steps 1 --ablation no-footwork-adaptor");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream ablated_file(in("ablated/config.json"));
  const auto ablated = nlohmann::json::parse(ablated_file)["trainer"]["config"];
  EXPECT_EQ(ablated["use_footwork_adaptor"], false) << ablated.dump();  // flags as booleans, sizes as integers
  EXPECT_EQ(ablated["use_fusion_projection"], true);
  EXPECT_EQ(ablated["one_stage_baseline"], false);
  EXPECT_TRUE(ablated["layers"].is_number_integer());

  const auto song = in("synth/musics/") + std::filesystem::directory_iterator(in("synth/musics"))->path().filename().string();
  r = run_troupe("--quiet --threads 1 generate " + song + " --dancers 2 --steps 2 --no-blend --model " + in("model") +
                 " --out " + in("dance") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto report = nlohmann::json::parse(r.output);
  EXPECT_EQ(report["model"].get<std::string>(), "tiny-test");
  EXPECT_EQ(report["frames"].get<int>(), 180);
  EXPECT_EQ(report["sampling"]["steps"].get<int>(), 2);
  EXPECT_EQ(report["sampling"]["guidance_weight"].get<double>(), 2.0);
  // Another guidance weight, the same seed: another dance.
  r = run_troupe("--quiet --threads 1 generate " + song + " --dancers 2 --steps 2 --guidance 0.5 --no-blend --model " +
                 in("model") + " --out " + in("dance-w05") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(r.output)["sampling"]["guidance_weight"].get<double>(), 0.5);
  EXPECT_NE(troupe::read_npz(in("dance/motion.npz")).array("poses").data,
            troupe::read_npz(in("dance-w05/motion.npz")).array("poses").data);
  // DDIM without its posterior noise: recorded, and another dance.
  EXPECT_EQ(report["sampling"]["eta"].get<double>(), 1.0);
  r = run_troupe("--quiet --threads 1 generate " + song + " --dancers 2 --steps 2 --eta 0 --no-blend --model " +
                 in("model") + " --out " + in("dance-eta0") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(r.output)["sampling"]["eta"].get<double>(), 0.0);
  EXPECT_NE(troupe::read_npz(in("dance/motion.npz")).array("poses").data,
            troupe::read_npz(in("dance-eta0/motion.npz")).array("poses").data);
  // The paper's fixed-count Fusion Projection, trained on the train split's one group (2 dancers).
  r = run_troupe("generate " + song + " --dancers 3 --model " + in("model") + " --out " + in("dance3"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "model tiny-test serves 2 to 2 dancers, not 3")) << r.output;
  EXPECT_FALSE(std::filesystem::exists(in("dance3")));
  std::filesystem::remove_all(dir);
}

// `data prepare --pad-to 3`: the 4-dancer sequence is skipped with its reason, the paper-fusion
// model trains on 3 (padded) dancers and then dances 2 (and its navigator plans 1), not 4.
TEST(Cli, PadToTrainsAFixedCountModelThatServesFewerDancers) {
  const auto dir = temp_path("troupe_cli_pad_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const auto in = [&](const std::string& name) { return dir + "/" + name; };
  auto r = run_troupe("--quiet synth --out " + in("synth") +
                      " --sequences 3 --dancers 2,4 --seconds 6 --seed 5 --sample-rate 22050");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_troupe("data prepare " + in("synth") + " --out " + in("cache") + " --window 60 --stride 30 --pad-to 0");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--pad-to")) << r.output;
  r = run_troupe("--threads 1 data prepare " + in("synth") + " --out " + in("cache") + " --window 60 --stride 30 --pad-to 3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "4 dancers, more than the 3 it is padded to (--pad-to)")) << r.output;
  for (const std::string& step :
       {"train dbn --data " + in("cache") + " --config tiny --out " + in("dbn") + " --steps 2",
        "train motion --data " + in("cache") + " --config tiny --out " + in("motion") + " --steps 2",
        "model pack --dbn " + in("dbn/checkpoint.pt") + " --motion " + in("motion/checkpoint.pt") + " --out " +
            in("model") + " --id padded-test"}) {
    r = run_troupe("--quiet --threads 1 " + step);
    ASSERT_EQ(r.exit_code, 0) << step << "\n" << r.output;
  }
  const auto song = in("synth/musics/") + std::filesystem::directory_iterator(in("synth/musics"))->path().filename().string();
  r = run_troupe("--quiet --threads 1 generate " + song + " --dancers 2 --steps 2 --no-blend --model " + in("model") +
                 " --out " + in("dance") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(r.output)["dancers"].get<int>(), 2);
  r = run_troupe("--threads 1 trajectories " + song + " --dancers 1 --model " + in("model") + " --out " +
                 in("one.json") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(r.output)["dancers"].get<int>(), 1);
  r = run_troupe("generate " + song + " --dancers 4 --model " + in("model") + " --out " + in("dance4"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "model padded-test serves 1 to 3 dancers, not 4 (its motion model was trained padded to 3)"))
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(in("dance4")));
  std::filesystem::remove_all(dir);
}

}  // namespace
