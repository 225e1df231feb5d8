// Quoting untrusted input in messages, reading small files whole, and the fps range.
#include "core/input.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>

#include "common/error_of.h"
#include "core/error.h"

namespace troupe {
namespace {

using troupe::testing::error_of;
namespace fs = std::filesystem;

std::string temp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("troupe_input_" + std::to_string(::getpid()) + "_" + name)).string();
}

TEST(Quote, ShortTextIsQuotedWhole) {
  EXPECT_EQ(quote("line"), "\"line\"");
  EXPECT_EQ(quote(""), "\"\"");
}

TEST(Quote, LongTextIsCutAndItsLengthGiven) {
  const std::string fifty_megabytes(50u << 20, 'x');
  const std::string quoted = quote(fifty_megabytes);
  EXPECT_EQ(quoted, "\"" + std::string(kQuoteChars, 'x') + "...\" (52428800 bytes)");
}

TEST(Quote, ControlCharactersAndQuotesStayOnOneLine) {
  EXPECT_EQ(quote("a\nb\"c\\d\x1b"), "\"a\\x0ab\\\"c\\\\d\\x1b\"");
}

TEST(Quote, BytesThatAreNotUtf8AreEscaped) {
  EXPECT_EQ(quote("bias :\x89Tensor"), "\"bias :\\x89Tensor\"");
  EXPECT_EQ(quote("\xc3"), "\"\\xc3\"");                   // a lead byte alone
  EXPECT_EQ(quote("T\xc3\xa4nzer"), "\"T\xc3\xa4nzer\"");  // UTF-8 stays as it is
}

TEST(Quote, ACutNeverSplitsAUtf8Character) {
  // 'a' then "ä" (2 bytes): a cut after 2 bytes would leave half of it.
  EXPECT_EQ(quote("a\xc3\xa4z", 2), "\"a...\" (4 bytes)");
  EXPECT_EQ(quote("a\xc3\xa4z", 3), "\"a\xc3\xa4...\" (4 bytes)");
}

TEST(Clip, CutsALibraryMessage) {
  EXPECT_EQ(clip("parse error; last read: '" + std::string(1000, 'y') + "'", 30),
            "parse error; last read: 'yyyyy...");
  EXPECT_EQ(clip("short"), "short");
}

TEST(ReadTextFile, ReadsASmallFile) {
  const std::string path = temp_path("small.json");
  std::ofstream(path) << "{\"a\": 1}";
  EXPECT_EQ(read_text_file(path, 100, "a plan"), "{\"a\": 1}");
  fs::remove(path);
}

TEST(ReadTextFile, DirectoriesMissingAndLargeFilesAreErrorsNamingThem) {
  const std::string dir = temp_path("dir.json");
  fs::create_directories(dir);
  EXPECT_EQ(error_of([&] { read_text_file(dir, 100, "a plan"); }), dir + ": is a directory, expected a plan");
  fs::remove(dir);
  EXPECT_EQ(error_of([&] { read_text_file(dir, 100, "a plan"); }), dir + ": no such file (expected a plan)");
  const std::string large = temp_path("large.json");
  std::ofstream(large) << std::string(101, ' ');
  EXPECT_EQ(error_of([&] { read_text_file(large, 100, "a plan"); }),
            large + ": is larger than 100 bytes, too large for a plan");
  EXPECT_EQ(read_text_file(large, 101, "a plan").size(), 101u);
  fs::remove(large);
}

TEST(CheckFps, AcceptsOneToAThousand) {
  for (const double fps : {1.0, 24.0, 30.0, 59.94, 1000.0}) EXPECT_NO_THROW(check_fps("m.npz", fps)) << fps;
}

TEST(CheckFps, RefusesWhatWouldBreakFrameTimes) {
  EXPECT_EQ(error_of([] { check_fps("m.npz: key 'fps'", 1e-320); }), "m.npz: key 'fps': fps is 9.99989e-321, expected 1 to 1000");
  for (const double fps : {0.0, -30.0, 0.5, 1000.5, 1e308, std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN()})
    EXPECT_THROW(check_fps("m.npz", fps), Error) << fps;
}

}  // namespace
}  // namespace troupe
