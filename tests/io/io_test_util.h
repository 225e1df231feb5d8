#pragma once
// Shared by the io tests: the fixture formula and a way to ask CPython + NumPy about our files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace troupe::testing {

inline std::string fixture(const std::string& rel) { return std::string(TROUPE_TEST_DATA) + "/" + rel; }

// tests/data/pickle/make_fixtures.py's ramp(): value[i] = (i % 61) * scale + offset over the
// C-order flat index.
inline std::vector<double> ramp(size_t count, double scale, double offset) {
  std::vector<double> v(count);
  for (size_t i = 0; i < count; ++i) v[i] = static_cast<double>(i % 61) * scale + offset;
  return v;
}

// Unique per process: ctest may run the test cases in parallel.
inline std::string temp_path(const std::string& file) {
  const std::string unique = "troupe_io_" + std::to_string(::getpid()) + "_" + file;
  return (std::filesystem::temp_directory_path() / unique).string();
}

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A python3 that can import NumPy (Debian's /usr/bin/python3; a pyenv shim on PATH may lack it),
// or "" when there is none.
inline std::string python_with_numpy() {
  for (const std::string candidate : {"/usr/bin/python3", "python3"})
    if (std::system((candidate + " -c 'import numpy' >/dev/null 2>&1").c_str()) == 0) return candidate;
  return "";
}

// Runs `script` with `argument` as sys.argv[1]; true when it exits 0 (its asserts held).
inline bool python_accepts(const std::string& python, const std::string& script, const std::string& argument) {
  const std::string script_path = temp_path("check.py");
  std::ofstream(script_path) << script;
  const int status = std::system((python + " " + script_path + " '" + argument + "'").c_str());
  std::filesystem::remove(script_path);
  return status == 0;
}

#define TROUPE_REQUIRE_PYTHON(python)                                      \
  const std::string python = ::troupe::testing::python_with_numpy();      \
  if (python.empty()) GTEST_SKIP() << "no python3 with NumPy installed"

}  // namespace troupe::testing
