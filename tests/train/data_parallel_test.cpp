// Data-parallel training as a user runs it: `troupe train ... --nproc 2` on loopback Gloo, against
// the same run in one process, resumed across process counts, and with a worker killed or hung.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/run_troupe.h"

namespace {

using troupe::testing::contains;
using troupe::testing::run_command;
using troupe::testing::run_troupe;
namespace fs = std::filesystem;

class DataParallel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = (fs::temp_directory_path() / ("troupe_ddp_" + std::to_string(::getpid()))).string();
    fs::remove_all(root_);
    for (const std::string& step :
         {"synth --out " + root_ + "/synth --sequences 3 --dancers 2,4 --seconds 6 --seed 5 --sample-rate 22050",
          "data prepare " + root_ + "/synth --out " + root_ + "/cache --window 60 --stride 30",
          "data prepare " + root_ + "/synth --out " + root_ + "/cache120 --window 120 --stride 60"}) {
      const auto r = run_troupe("--quiet --threads 1 " + step);
      ASSERT_EQ(r.exit_code, 0) << step << "\n" << r.output;
    }
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  static std::string path(const std::string& name) { return root_ + "/" + name; }

  // `troupe train NETWORK` into OUT with the given extra options; returns the run.
  static troupe::testing::CommandRun train(const std::string& network, const std::string& out,
                                           const std::string& options) {
    return run_troupe("--quiet train " + network + " --out " + path(out) + " --log-every 1 " + options);
  }

  // The logged training losses of a run, by step.
  static std::vector<double> losses(const std::string& out) {
    std::vector<double> by_step;
    std::ifstream log(path(out) + "/train_log.jsonl");
    for (std::string line; std::getline(log, line);) {
      const auto j = nlohmann::json::parse(line);
      if (j["split"] == "train") by_step.push_back(j["loss"].get<double>());
    }
    return by_step;
  }

  static void expect_same_losses(const std::vector<double>& a, const std::vector<double>& b) {
    ASSERT_EQ(a.size(), b.size());
    ASSERT_FALSE(a.empty());
    for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-4 * std::abs(a[i])) << "step " << i + 1;
  }

  static std::string root_;
};
std::string DataParallel::root_;


std::string motion_options(const std::string& root) {
  return "--data " + root + "/cache --config tiny --batch 4";
}

// The tiny denoiser has dropout (0.1), so masks, noise, times and condition dropout must all be
// each sample's own for the two runs to agree; the small DBN has dropout and input noise too.
TEST_F(DataParallel, TwoProcessesLogTheSameLossesAsOne) {
  for (const auto& [network, options] : std::vector<std::pair<std::string, std::string>>{
           {"motion", motion_options(root_) + " --steps 4"},
           {"dbn", "--data " + path("cache120") + " --config small --batch 4 --steps 3 --input-noise 0.03"}}) {
    const auto one = train(network, network + "_one", "--threads 1 " + options);
    ASSERT_EQ(one.exit_code, 0) << one.output;
    const auto two = train(network, network + "_two", "--nproc 2 " + options);
    ASSERT_EQ(two.exit_code, 0) << two.output;
    expect_same_losses(losses(network + "_one"), losses(network + "_two"));
    EXPECT_NE(losses(network + "_one")[0], losses(network + "_one")[1]);  // the steps do differ
  }
}

TEST_F(DataParallel, ResumesAcrossProcessCounts) {
  const std::string options = motion_options(root_);
  ASSERT_EQ(train("motion", "straight", "--threads 1 --steps 4 " + options).exit_code, 0);
  // Two processes, then one; and one, then two.
  ASSERT_EQ(train("motion", "two_then_one", "--nproc 2 --steps 2 " + options).exit_code, 0);
  auto r = train("motion", "two_then_one", "--threads 1 --steps 4 --resume " + options);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_EQ(train("motion", "one_then_two", "--threads 1 --steps 2 " + options).exit_code, 0);
  r = train("motion", "one_then_two", "--nproc 2 --steps 4 --resume " + options);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_same_losses(losses("straight"), losses("two_then_one"));
  expect_same_losses(losses("straight"), losses("one_then_two"));
}

// Starts a long two-process run in the background, waits for its first checkpoint, then does
// `to_worker` (a shell command taking a pid) to rank 1. Returns the launcher's exit code and output.
troupe::testing::CommandRun disturb_rank_one(const std::string& out, const std::string& options,
                                             const std::string& to_worker) {
  const std::string log = out + ".log", rc = out + ".rc";
  const std::string script =
      "(" + std::string(TROUPE_BINARY) + " --quiet train motion --out " + out + " --nproc 2 --steps 1000000 " +
      "--checkpoint-every 2 " + options + " > " + log + " 2>&1; echo $? > " + rc + ") & " +
      "for i in $(seq 600); do [ -f " + out + "/checkpoint.pt ] && break; sleep 0.1; done; " +
      // The workers run as "troupe ..." (argv[0]), the launcher by its path; rank 1 started second.
      "worker=$(pgrep -f '^troupe .*--out " + out + " ' | sort -n | sed -n 2p); " + to_worker + " $worker; " +
      "for i in $(seq 900); do [ -f " + rc + " ] && break; sleep 0.1; done; cat " + rc + " " + log;
  return run_command(script);
}

// Whether a process of the run in OUT is alive ("[-]" keeps pgrep's own shell from matching).
bool any_process_of(const std::string& out) { return run_command("pgrep -f -- '[-]-out " + out + " '").exit_code == 0; }

TEST_F(DataParallel, AKilledWorkerEndsTheRunNamingItsRank) {
  const std::string out = path("killed");
  const auto r = disturb_rank_one(out, motion_options(root_), "kill -9");
  EXPECT_EQ(r.output.substr(0, 2), "1\n") << r.output;  // the launcher's exit code
  EXPECT_TRUE(contains(r.output, "training stopped: rank 1 was killed by signal 9")) << r.output;
  EXPECT_FALSE(any_process_of(out));  // no orphans
  // The last checkpoint is whole: one process resumes it.
  const auto resumed = run_troupe("--quiet --threads 1 train motion --out " + out + " --resume --steps 1 " +
                                  motion_options(root_));
  EXPECT_EQ(resumed.exit_code, 0) << resumed.output;
}

TEST_F(DataParallel, AHungWorkerEndsTheRunWithinTheTimeout) {
  const std::string out = path("hung");
  const auto r = disturb_rank_one(out, motion_options(root_) + " --timeout 2", "kill -STOP");
  EXPECT_EQ(r.output.substr(0, 2), "1\n") << r.output;
  EXPECT_TRUE(contains(r.output, "timed out") || contains(r.output, "Timed out")) << r.output;
  EXPECT_TRUE(contains(r.output, "training stopped: rank 1 stopped responding")) << r.output;
  EXPECT_FALSE(any_process_of(out));
}

TEST_F(DataParallel, ClearErrors) {
  auto r = train("motion", "uneven", "--nproc 2 --steps 1 --data " + path("cache") + " --config tiny --batch 3");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.output, "a batch of 3 does not split evenly over 2 processes")) << r.output;
  EXPECT_FALSE(any_process_of(path("uneven")));

  r = run_command("WORLD_SIZE=2 " + std::string(TROUPE_BINARY) + " --quiet train motion --out " + path("nested") +
                  " --nproc 2 " + motion_options(root_));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.output, "WORLD_SIZE is already set")) << r.output;

  r = run_command("WORLD_SIZE=2 RANK=2 " + std::string(TROUPE_BINARY) + " --quiet train motion --out " +
                  path("bad_rank") + " " + motion_options(root_));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.output, "RANK=2 is not below WORLD_SIZE=2")) << r.output;

  r = train("motion", "nccl", "--nproc 2 --steps 1 --backend nccl " + motion_options(root_));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.output, "--backend nccl: this build's libtorch has no NCCL")) << r.output;
}

}  // namespace
