#include "core/npz.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "common/zip_members.h"
#include "core/error.h"
#include "io_test_util.h"

namespace troupe {
namespace {

using troupe::testing::fixture;
using troupe::testing::ramp;
using troupe::testing::read_bytes;
using troupe::testing::temp_path;
using Shape = std::vector<size_t>;
using troupe::testing::write_zip;

void expect_array(const Npz& npz, const std::string& name, const Shape& shape, const std::string& dtype,
                  const std::vector<double>& values) {
  const NpyArray& a = npz.array(name);
  EXPECT_EQ(a.shape, shape) << name;
  EXPECT_EQ(a.dtype, dtype) << name;
  EXPECT_EQ(a.data, values) << name;
}

class NumpyNpz : public ::testing::TestWithParam<const char*> {};

// make_fixtures.py npz_members(), through np.savez and np.savez_compressed.
TEST_P(NumpyNpz, ReadsEveryMember) {
  const Npz npz = read_npz(fixture(std::string("npz/") + GetParam()));
  EXPECT_EQ(npz.arrays.size(), 5u);
  expect_array(npz, "poses", {2, 3, 4}, "<f4", ramp(24, 0.125, -3.0));
  expect_array(npz, "trans", {3, 3}, "<f8", ramp(9, 0.5, -1.25));  // stored Fortran-ordered
  expect_array(npz, "counts", {2, 2}, "<i4", ramp(4, 3, -2));
  expect_array(npz, "flags", {3}, "|b1", {1, 0, 1});
  expect_array(npz, "fps", {}, "<i8", {30});
  EXPECT_EQ(npz.strings.size(), 2u);
  EXPECT_EQ(npz.string("up"), "z");
  EXPECT_EQ(npz.string("title"), "T\xc3\xa4nzer \xe2\x99\xaa");
}

INSTANTIATE_TEST_SUITE_P(SavezAndCompressed, NumpyNpz,
                         ::testing::Values("motion_savez.npz", "motion_savez_compressed.npz"),
                         [](const auto& info) { return info.index == 0 ? "savez" : "savez_compressed"; });

// A motion export as Troupe writes it: float32 poses, float32 trans, int64 fps, up axis.
NpzWriter motion_writer() {
  NpzWriter w;
  std::vector<float> poses(2 * 4 * 72);
  for (size_t i = 0; i < poses.size(); ++i) poses[i] = static_cast<float>(ramp(poses.size(), 0.125, -3.0)[i]);
  w.add_float32("poses", {2, 4, 72}, poses.data());
  w.add("trans", NpyArray{{2, 4, 3}, ramp(24, 0.5, -1.25), "<f4"});
  w.add("frame_ids", NpyArray{{4}, {0, 1, -2, 1099511627777.0}, "<i8"});
  w.add_int64("fps", 30);
  w.add_string("up", "z");
  w.add_string("title", "T\xc3\xa4nzer \xe2\x99\xaa \xf0\x9f\x8e\xb5");  // 4-byte UTF-8 too
  w.add_string("empty", "");
  w.add_string("inner_nul", std::string("a\0b", 3));
  return w;
}

TEST(NpzWrite, OurReaderReadsBackEverything) {
  const std::string path = temp_path("motion.npz");
  motion_writer().write(path);
  const Npz npz = read_npz(path);
  expect_array(npz, "poses", {2, 4, 72}, "<f4", ramp(576, 0.125, -3.0));
  expect_array(npz, "trans", {2, 4, 3}, "<f4", ramp(24, 0.5, -1.25));
  expect_array(npz, "frame_ids", {4}, "<i8", {0, 1, -2, 1099511627777.0});
  expect_array(npz, "fps", {}, "<i8", {30});
  EXPECT_EQ(npz.string("up"), "z");
  EXPECT_EQ(npz.string("title"), "T\xc3\xa4nzer \xe2\x99\xaa \xf0\x9f\x8e\xb5");
  EXPECT_EQ(npz.string("empty"), "");
  EXPECT_EQ(npz.string("inner_nul"), std::string("a\0b", 3));
  std::filesystem::remove(path);
}

constexpr char kPythonCheck[] = R"(
import sys, zipfile
import numpy as np
path = sys.argv[1]
assert all(i.compress_type == zipfile.ZIP_STORED for i in zipfile.ZipFile(path).infolist())
assert all(i.date_time == (1980, 1, 1, 0, 0, 0) for i in zipfile.ZipFile(path).infolist())  # as np.savez
d = np.load(path)
assert sorted(d.files) == ['empty', 'fps', 'frame_ids', 'inner_nul', 'poses', 'title', 'trans', 'up'], d.files
p = d['poses']
assert p.dtype == np.float32 and p.shape == (2, 4, 72)
assert (p.ravel() == (np.arange(576) % 61) * 0.125 - 3.0).all()
assert d['trans'].dtype == np.float32 and (d['trans'].ravel() == np.arange(24) * 0.5 - 1.25).all()
assert d['frame_ids'].dtype == np.int64 and d['frame_ids'].tolist() == [0, 1, -2, 2**40 + 1]
assert d['fps'].dtype == np.int64 and d['fps'].shape == () and int(d['fps']) == 30
assert d['up'].dtype == np.dtype('<U1') and str(d['up']) == 'z'
assert str(d['title']) == 'T\u00e4nzer \u266a \U0001f3b5', str(d['title'])
assert str(d['empty']) == ''
assert str(d['inner_nul']) == 'a\x00b', repr(str(d['inner_nul']))
)";

TEST(NpzWrite, NumpyLoadsOurNpz) {
  TROUPE_REQUIRE_PYTHON(python);
  const std::string path = temp_path("motion_for_numpy.npz");
  motion_writer().write(path);
  EXPECT_TRUE(troupe::testing::python_accepts(python, kPythonCheck, path));
  std::filesystem::remove(path);
}

// Every member carries numpy's fixed 1980-01-01 stamp, not the clock: the same arrays written
// twice give the same bytes.
TEST(NpzWrite, SameArraysGiveTheSameBytes) {
  const std::string first = temp_path("stamp_1.npz"), second = temp_path("stamp_2.npz");
  motion_writer().write(first);
  motion_writer().write(second);
  const std::string bytes = read_bytes(first);
  ASSERT_GT(bytes.size(), 14u);
  EXPECT_EQ(bytes.substr(10, 4), std::string("\x00\x00\x21\x00", 4)) << "the first member's DOS time and date";
  EXPECT_EQ(read_bytes(second), bytes);
  std::filesystem::remove(first);
  std::filesystem::remove(second);
}

TEST(NpzWrite, RefusesWhatNumpyCouldNotReadBack) {
  NpzWriter w;
  w.add_int64("fps", 30);
  EXPECT_THROW(w.add_int64("fps", 60), Error);                   // a member twice
  EXPECT_THROW(w.add_string("bad", "\xc3"), Error);              // cut UTF-8
  EXPECT_THROW(w.add_string("overlong", "\xc0\xaf"), Error);     // '/' spelled in two bytes
  EXPECT_THROW(w.add_string("surrogate", "\xed\xa0\x80"), Error);
  EXPECT_THROW(w.add("ids", NpyArray{{1}, {0.5}, "<i8"}), Error);
  EXPECT_THROW(NpzWriter().write(temp_path("nothing.npz")), Error);
  EXPECT_FALSE(std::filesystem::exists(temp_path("nothing.npz")));
}

TEST(NpzRead, BrokenFilesAreErrorsNamingTheFile) {
  const auto expect_error_naming = [](const std::string& path) {
    try {
      read_npz(path);
      ADD_FAILURE() << "read " << path;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  };
  expect_error_naming("/nonexistent/motion.npz");
  expect_error_naming(std::filesystem::temp_directory_path().string());
  const std::string original = read_bytes(fixture("npz/motion_savez_compressed.npz"));
  const std::string path = temp_path("broken.npz");
  for (const size_t keep : {size_t{0}, size_t{100}, original.size() / 2, original.size() - 1}) {
    std::ofstream(path, std::ios::binary) << original.substr(0, keep);
    expect_error_naming(path);
  }
  std::string flipped = original;
  flipped[original.size() / 3] ^= 0x55;  // inside a deflated member: CRC or inflate error
  std::ofstream(path, std::ios::binary) << flipped;
  expect_error_naming(path);
  std::filesystem::remove(path);
}

// Model files, like libtorch checkpoints, are zips of stored (uncompressed) members: a flipped
// byte in a tensor inflates fine, and only its CRC-32 tells.
TEST(ZipIntegrity, EveryMembersChecksumIsVerified) {
  const std::string model = std::string(TROUPE_TEST_DATA) + "/../../models/troupe-synth-v3/dbn.npz";
  EXPECT_NO_THROW(check_zip_integrity(model, size_t{1} << 30));
  const auto message_of = [](const std::string& path, size_t max_bytes) {
    try {
      check_zip_integrity(path, max_bytes);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message_of(model, 1000).find("archive holds more than 1000 bytes"), std::string::npos);
  std::string flipped = read_bytes(model);
  flipped[flipped.size() / 2] ^= 0x10;
  const std::string path = temp_path("flipped.pt");
  std::ofstream(path, std::ios::binary) << flipped;
  const std::string message = message_of(path, size_t{1} << 30);
  EXPECT_NE(message.find(path + ": archive member \""), std::string::npos) << message;
  EXPECT_NE(message.find("is corrupt"), std::string::npos) << message;
  EXPECT_NE(message_of("/nonexistent/x.pt", 1000).find("/nonexistent/x.pt: not a readable archive"), std::string::npos);
  std::filesystem::remove(path);
}

TEST(NpzRead, MissingMembersAreErrorsNamingThem) {
  const Npz npz = read_npz(fixture("npz/motion_savez.npz"));
  try {
    npz.array("root_orient");
    FAIL() << "found a member that is not there";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("root_orient"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("motion_savez.npz"), std::string::npos) << e.what();
  }
  EXPECT_THROW(npz.string("poses"), Error);  // an array, not a string
}

// The message of the Error `read` throws, or "" when it reads.
std::string read_error(const std::function<void()>& read) {
  try {
    read();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// A zip bomb: 4 MiB of zeros deflate to a few kilobytes. With a 1 MiB budget the member is refused
// from its header alone, naming the file, the member and both sizes; with room it reads.
TEST(NpzLimits, AMemberLargerThanTheBudgetIsRefusedFromItsHeader) {
  const std::string path = temp_path("bomb.npz");
  const size_t floats = size_t{1} << 20;
  write_zip(path, {{"poses.npy", npy_bytes("<f4", {floats}, std::string(4 * floats, '\0'))}}, true);
  ASSERT_LT(std::filesystem::file_size(path), 64u << 10);
  const std::string refused = read_error([&] { read_npz(path, size_t{1} << 20); });
  EXPECT_NE(refused.find(path + " member \"poses.npy\""), std::string::npos) << refused;
  EXPECT_NE(refused.find("declares 4194304 bytes of data, more than the 1048576"), std::string::npos) << refused;
  EXPECT_EQ(read_npz(path, 4 * floats).array("poses").size(), floats);
  std::filesystem::remove(path);
}

// The budget is for the whole archive: two members that fit one by one may not fit together.
TEST(NpzLimits, TheBudgetCountsEveryMember) {
  const std::string path = temp_path("two.npz");
  const std::string member = npy_bytes("<f8", {100}, std::string(800, '\0'));
  write_zip(path, {{"a.npy", member}, {"b.npy", member}}, false);
  EXPECT_EQ(read_error([&] { read_npz(path, 1600); }), "");
  const std::string refused = read_error([&] { read_npz(path, 1599); });
  EXPECT_NE(refused.find("member \"b.npy\": its npy header declares 800 bytes of data, more than the 799"),
            std::string::npos)
      << refused;
  std::filesystem::remove(path);
}

// A header that claims more than the zip says the member holds is refused without inflating,
// and so is data running on past what the header declares (a bomb behind a small header).
TEST(NpzLimits, HeaderAndMemberSizesMustAgree) {
  const std::string path = temp_path("sizes.npz");
  write_zip(path, {{"poses.npy", npy_bytes("<f4", {1000}, std::string(10, '\0'))}}, true);
  const std::string short_data = read_error([&] { read_npz(path); });
  EXPECT_NE(short_data.find("truncated npy data: the zip declares"), std::string::npos) << short_data;
  write_zip(path, {{"poses.npy", npy_bytes("<f4", {2}, std::string(size_t{16} << 20, '\0'))}}, true);
  const std::string long_data = read_error([&] { read_npz(path); });
  EXPECT_NE(long_data.find(path + " member \"poses.npy\": holds more bytes than its npy header declares"),
            std::string::npos)
      << long_data;
  std::filesystem::remove(path);
}

// An array of strings is named as such, before its size is weighed.
TEST(NpzLimits, StringArraysAreRefusedAsSuch) {
  const std::string path = temp_path("strings.npz");
  write_zip(path, {{"names.npy", npy_bytes("<U2", {3}, std::string(24, 'a'))}}, false);
  const std::string refused = read_error([&] { read_npz(path); });
  EXPECT_NE(refused.find(path + " member \"names.npy\": string arrays are not supported"), std::string::npos) << refused;
  std::filesystem::remove(path);
}

// A shape whose byte count overflows 64 bits is refused, not wrapped to a small allocation.
TEST(NpzLimits, AnOverflowingShapeIsRefused) {
  const std::string path = temp_path("overflow.npz");
  write_zip(path, {{"poses.npy", npy_bytes("<f8", {size_t{1} << 40, size_t{1} << 30}, "")}}, false);
  const std::string refused = read_error([&] { read_npz(path); });
  EXPECT_NE(refused.find("npy shape is too large"), std::string::npos) << refused;
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace troupe
