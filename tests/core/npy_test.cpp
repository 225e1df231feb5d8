#include "core/npy.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/error_of.h"
#include "core/error.h"

namespace troupe {
namespace {

using troupe::testing::error_of;

std::string shared(const std::string& rel) { return std::string(TROUPE_SHARED_DIR) + "/" + rel; }

TEST(Npy, WriteThenReadRoundTrips) {
  const std::vector<float> values = {1.5f, -2.f, 0.f, 3.25f, 1e-3f, 7.f};
  const auto path = (std::filesystem::temp_directory_path() / "troupe_npy_roundtrip.npy").string();
  write_npy_float32(path, {2, 3}, values.data());
  const NpyArray a = read_npy(path);
  ASSERT_EQ(a.shape, (std::vector<size_t>{2, 3}));
  for (size_t i = 0; i < values.size(); ++i) EXPECT_EQ(a.data[i], values[i]);
  std::filesystem::remove(path);
}

TEST(Npy, HeaderIsPaddedTo64BytesAsNumpyRequires) {
  const float v = 1.f;
  const std::string bytes = npy_bytes_float32({1}, &v);
  EXPECT_EQ((bytes.size() - sizeof(float)) % 64, 0u);
  EXPECT_NE(bytes.find("'shape': (1,)"), std::string::npos);
}

TEST(Npy, ReadsFortranOrderedGoldenAsCOrder) {
  // The librosa goldens are float64 Fortran-ordered (301, 438); column 53 is the beat one-hot.
  const NpyArray a = read_npy(shared("audio_golden_librosa092/click120__tcd_feature438.npy"));
  ASSERT_EQ(a.shape, (std::vector<size_t>{301, 438}));
  double beats = 0;
  for (size_t t = 0; t < 301; ++t) {
    const double v = a.data[t * 438 + 53];
    EXPECT_TRUE(v == 0.0 || v == 1.0) << "frame " << t;
    beats += v;
  }
  EXPECT_GT(beats, 5);  // a 120-BPM click train over 5 s has ~10 beats
  EXPECT_LT(beats, 12);
}

TEST(Npy, TruncatedFileIsAnErrorNamingTheFile) {
  const float v[4] = {1, 2, 3, 4};
  std::string bytes = npy_bytes_float32({4}, v);
  bytes.resize(bytes.size() - 3);
  try {
    parse_npy(bytes, "broken.npy");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.npy"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos);
  }
}

TEST(Npy, NonNpyBytesAreRejected) {
  EXPECT_THROW(parse_npy("hello world, not numpy", "x.npy"), Error);
  EXPECT_THROW(read_npy("/nonexistent/file.npy"), Error);
}

// Found by fuzz/npy.cpp's reasoning: a 65,000-byte header overflowed the stack in std::regex.
// Headers past NumPy's own 10,000-byte limit are refused before they are matched.
TEST(Npy, HeadersLongerThanNumpyReadsAreRefused) {
  const auto with_descr_of = [](size_t length) {
    const std::string header = "{'descr': '" + std::string(length, 'a') + "', 'fortran_order': False, 'shape': (3,), }";
    const uint32_t size = static_cast<uint32_t>(header.size());
    std::string bytes = std::string("\x93NUMPY\x02\x00", 8);
    for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<char>((size >> (8 * i)) & 0xFF));
    return bytes + header;
  };
  const std::string refused = error_of([&] { parse_npy(with_descr_of(65000), "long.npy"); });
  EXPECT_EQ(refused, "long.npy: npy header is 65054 bytes, more than the 10000 NumPy reads");
  // Just under the limit, the header is read (and its made-up dtype refused as such).
  const std::string read = error_of([&] { parse_npy(with_descr_of(9900), "long.npy"); });
  EXPECT_NE(read.find("unsupported npy dtype \"aaaa"), std::string::npos) << read.substr(0, 200);
  EXPECT_LT(read.size(), 200u) << read.substr(0, 200);
}

}  // namespace
}  // namespace troupe
