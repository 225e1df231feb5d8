#include <gtest/gtest.h>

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
