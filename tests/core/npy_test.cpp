#include "core/npy.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"

namespace troupe {
namespace {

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

}  // namespace
}  // namespace troupe
