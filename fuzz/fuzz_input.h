#pragma once
// What every harness shares: the one outcome a hostile input may have besides success is a
// troupe::Error ("<input>: <problem>"). Any other exception is a finding, like a sanitizer report:
// it would reach the user as "internal error" without the input named.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>

#include "core/error.h"

namespace troupe::fuzz {

template <typename F>
void expect_only_troupe_errors(F&& parse) {
  try {
    parse();
  } catch (const Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "a non-troupe exception escaped: %s\n", e.what());
    std::abort();
  }
}

// The input as a file, for readers that take a path (libzip, libsndfile). In /dev/shm when there
// is one: a file per input on disk would make the fuzzer disk-bound. One name per process.
inline std::string input_file(const uint8_t* data, size_t size, const std::string& extension) {
  const char* dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  const std::string path = std::string(dir) + "/troupe_fuzz_" + std::to_string(getpid()) + extension;
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace troupe::fuzz
