#pragma once
// Runs shell commands, and build/troupe as a user would, for tests of exit codes, messages and
// files. A test target that calls run_troupe defines TROUPE_BINARY, the program under test.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace troupe::testing {

struct CommandRun {
  int exit_code;
  std::string output;  // stdout and stderr together
};

inline CommandRun run_command(const std::string& command) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return {-1, "popen failed"};
  std::string output;
  std::array<char, 4096> buffer{};
  while (size_t n = fread(buffer.data(), 1, buffer.size(), pipe)) output.append(buffer.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

#ifdef TROUPE_BINARY
inline CommandRun run_troupe(const std::string& args) { return run_command(std::string(TROUPE_BINARY) + " " + args); }
#endif

inline bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace troupe::testing
