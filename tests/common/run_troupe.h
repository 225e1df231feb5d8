#pragma once
// Runs build/troupe as a user would, for tests of exit codes, messages and files. The test
// target defines TROUPE_BINARY, the path of the program under test.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace troupe::testing {

struct TroupeRun {
  int exit_code;
  std::string output;  // stdout and stderr together
};

inline TroupeRun run_troupe(const std::string& args) {
  const std::string command = std::string(TROUPE_BINARY) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return {-1, "popen failed"};
  std::string output;
  std::array<char, 4096> buffer{};
  while (size_t n = fread(buffer.data(), 1, buffer.size(), pipe)) output.append(buffer.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

inline bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace troupe::testing
