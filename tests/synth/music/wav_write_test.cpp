// PCM16 WAV writing: the round trip through decode_file, clipping, and failures that name the
// path and leave nothing behind.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "audio/decode.h"
#include "audio/wav_write.h"
#include "core/error.h"

namespace troupe::audio {
namespace {

namespace fs = std::filesystem;

std::string temp_path(const std::string& name) { return ::testing::TempDir() + "troupe_wav_write_" + name; }

// Every level from -1 to 1 in steps that are not a multiple of 1/32768, plus values beyond.
std::vector<float> ramp_with_overshoot() {
  std::vector<float> samples;
  for (double x = -1.25; x <= 1.25; x += 0.000123) samples.push_back(static_cast<float>(x));
  return samples;
}

TEST(WavWrite, RoundTripsThroughDecodeWithinOneLevel) {
  const std::string path = temp_path("ramp.wav");
  const std::vector<float> samples = ramp_with_overshoot();
  write_wav_pcm16(path, samples, 22050);
  const Audio audio = decode_file(path);
  EXPECT_EQ(audio.sample_rate, 22050);
  ASSERT_EQ(audio.samples.size(), samples.size());
  double worst = 0.0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const double expected = std::clamp(static_cast<double>(samples[i]), -1.0, 1.0);
    worst = std::max(worst, std::abs(audio.samples[i] - expected));
  }
  EXPECT_LE(worst, 1.0 / 32768.0);
  fs::remove(path);
}

TEST(WavWrite, KeepsSilenceAndOverwritesAnOldFile) {
  const std::string path = temp_path("overwrite.wav");
  write_wav_pcm16(path, std::vector<float>(1000, 0.5f), 8000);
  write_wav_pcm16(path, std::vector<float>(10, 0.0f), 16000);
  const Audio audio = decode_file(path);
  EXPECT_EQ(audio.sample_rate, 16000);
  EXPECT_EQ(audio.samples, std::vector<float>(10, 0.0f));
  fs::remove(path);
}

void expect_error_naming(const std::string& path, const std::function<void()>& write) {
  try {
    write();
    FAIL() << "no error for " << path;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(WavWrite, UnwritablePathThrowsNamingItAndLeavesNoFile) {
  const std::string missing_dir = temp_path("no_such_dir/song.wav");
  expect_error_naming(missing_dir, [&] { write_wav_pcm16(missing_dir, {0.1f, 0.2f}, 44100); });
  EXPECT_FALSE(fs::exists(fs::path(missing_dir).parent_path()));

  // A directory in the way: the temporary sibling is written, cannot be renamed, and is removed.
  const fs::path parent = temp_path("blocked");
  fs::remove_all(parent);
  fs::create_directories(parent / "song.wav");
  const std::string blocked = (parent / "song.wav").string();
  expect_error_naming(blocked, [&] { write_wav_pcm16(blocked, {0.1f, 0.2f}, 44100); });
  EXPECT_EQ(std::distance(fs::directory_iterator(parent), fs::directory_iterator()), 1);
  EXPECT_TRUE(fs::is_directory(blocked));
  fs::remove_all(parent);
}

TEST(WavWrite, RejectsBadRateAndNonFiniteSamples) {
  const std::string path = temp_path("bad.wav");
  expect_error_naming(path, [&] { write_wav_pcm16(path, {0.1f}, 0); });
  expect_error_naming(path, [&] { write_wav_pcm16(path, {0.1f, std::nanf("")}, 44100); });
  EXPECT_FALSE(fs::exists(path));
}

}  // namespace
}  // namespace troupe::audio
