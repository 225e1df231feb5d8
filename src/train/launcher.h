#pragma once
// `troupe train ... --nproc N`: this program started again as N worker processes on this
// machine, with torchrun's environment (RANK, LOCAL_RANK, WORLD_SIZE, LOCAL_WORLD_SIZE,
// MASTER_ADDR=127.0.0.1, MASTER_PORT: a free port) so that each joins the others (distributed.h).
//
// The launcher only watches. When a worker fails, the others are stopped and the launcher names
// the rank to blame: one killed by a signal, else one still running when the rest have given up
// (it hangs: the others' collectives timed out), else the first to exit with an error. Workers
// die with the launcher (no orphans).
#include <chrono>
#include <string>
#include <vector>

namespace troupe::train {

struct LaunchResult {
  bool ok = true;
  std::string problem;  // which rank failed and how, when !ok
};

// Runs `arguments` (argv[1..] of the worker command) as `processes` workers of this executable
// and waits for all of them. `grace`: how long the others get to end after a failure before
// they are killed.
LaunchResult run_local_workers(int processes, const std::vector<std::string>& arguments,
                               std::chrono::seconds grace = std::chrono::seconds(10));

}  // namespace troupe::train
