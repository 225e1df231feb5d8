#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/npy.h"

#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace {

struct Result {
  int exit_code;
  std::string output;  // stdout and stderr together
};

Result run_troupe(const std::string& args) {
  const std::string command = std::string(TROUPE_BINARY) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return {-1, "popen failed"};
  std::string output;
  std::array<char, 4096> buffer{};
  while (size_t n = fread(buffer.data(), 1, buffer.size(), pipe)) output.append(buffer.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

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
