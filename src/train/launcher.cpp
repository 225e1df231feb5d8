#include "train/launcher.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <map>
#include <thread>

#include "core/error.h"

namespace troupe::train {
namespace {

// A TCP port on loopback that nothing listens on now (the kernel picks it).
int free_loopback_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw Error(std::string("--nproc: cannot open a socket (") + std::strerror(errno) + ")");
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof(address);
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0 &&
                  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0;
  ::close(fd);
  if (!ok) throw Error("--nproc: cannot find a free port on 127.0.0.1");
  return ntohs(address.sin_port);
}

[[noreturn]] void become_worker(int rank, int processes, int port, const std::vector<std::string>& arguments) {
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // no orphans when the launcher dies
  const auto set = [](const char* name, const std::string& value) { ::setenv(name, value.c_str(), 1); };
  set("RANK", std::to_string(rank));
  set("LOCAL_RANK", std::to_string(rank));
  set("WORLD_SIZE", std::to_string(processes));
  set("LOCAL_WORLD_SIZE", std::to_string(processes));
  set("MASTER_ADDR", "127.0.0.1");
  set("MASTER_PORT", std::to_string(port));
  std::vector<std::string> owned{"troupe"};
  owned.insert(owned.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (auto& a : owned) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv("/proc/self/exe", argv.data());
  std::fprintf(stderr, "error: rank %d: cannot start the worker (%s)\n", rank, std::strerror(errno));
  ::_exit(127);
}

std::string how_it_ended(int status) {
  if (WIFSIGNALED(status)) return std::string("was killed by signal ") + std::to_string(WTERMSIG(status)) + " (" +
                                  ::strsignal(WTERMSIG(status)) + ")";
  return "exited with status " + std::to_string(WEXITSTATUS(status));
}

bool failed(int status) { return !(WIFEXITED(status) && WEXITSTATUS(status) == 0); }

}  // namespace

LaunchResult run_local_workers(int processes, const std::vector<std::string>& arguments, std::chrono::seconds grace) {
  const int port = free_loopback_port();
  std::map<pid_t, int> running;  // pid -> rank
  for (int rank = 0; rank < processes; ++rank) {
    const pid_t pid = ::fork();
    if (pid < 0) throw Error(std::string("--nproc: cannot start a worker (") + std::strerror(errno) + ")");
    if (pid == 0) become_worker(rank, processes, port, arguments);
    running[pid] = rank;
  }

  std::map<int, int> ended;  // rank -> wait status
  const auto reap = [&](int flags) {
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, flags);
    if (pid <= 0) return false;
    if (const auto it = running.find(pid); it != running.end()) {
      ended[it->second] = status;
      running.erase(it);
    }
    return true;
  };
  int first_failure = -1;
  while (!running.empty() && first_failure < 0) {
    if (!reap(0)) break;
    for (const auto& [rank, status] : ended)
      if (failed(status)) first_failure = rank;
  }
  if (first_failure < 0) return {};

  // Let the others notice and end on their own, then stop whoever is left.
  const auto deadline = std::chrono::steady_clock::now() + grace;
  while (!running.empty() && std::chrono::steady_clock::now() < deadline) {
    if (!reap(WNOHANG)) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::vector<int> hung;
  for (const auto& [pid, rank] : running) {
    hung.push_back(rank);
    ::kill(pid, SIGKILL);
  }
  while (!running.empty() && reap(0)) {
  }

  LaunchResult result{false, ""};
  for (const auto& [rank, status] : ended) {
    const bool ours = std::find(hung.begin(), hung.end(), rank) != hung.end();
    if (!ours && WIFSIGNALED(status)) {
      result.problem = "rank " + std::to_string(rank) + " " + how_it_ended(status);
      return result;
    }
  }
  if (!hung.empty()) {
    result.problem = "rank " + std::to_string(hung.front()) + " stopped responding (killed " +
                     std::to_string(grace.count()) + " s after the others ended)";
    return result;
  }
  result.problem = "rank " + std::to_string(first_failure) + " " + how_it_ended(ended[first_failure]);
  return result;
}

}  // namespace troupe::train
