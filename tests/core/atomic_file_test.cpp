#include "core/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"

namespace troupe {
namespace {
namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(AtomicFile, FailedWriteKeepsThePreviousFileAndLeavesNoTemporary) {
  const fs::path dir = fs::temp_directory_path() / "troupe_atomic_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto path = (dir / "out.txt").string();
  write_file_atomically(path, [](std::ostream& out) { out << "first"; });
  EXPECT_EQ(slurp(path), "first");
  EXPECT_THROW(write_file_atomically(path,
                                     [](std::ostream& out) {
                                       out << "half";
                                       throw Error("writer failed midway");
                                     }),
               Error);
  EXPECT_EQ(slurp(path), "first");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  fs::remove_all(dir);
}

TEST(AtomicFile, UnwritableDestinationIsAnErrorNamingIt) {
  try {
    write_file_atomically("/nonexistent-dir/out.txt", [](std::ostream& out) { out << "x"; });
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/out.txt"), std::string::npos);
  }
}

}  // namespace
}  // namespace troupe
