// Decoding across containers, codecs, rates and channel counts, PCM16 slicing, and bad input.
#include <gtest/gtest.h>
#include <sndfile.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>

#include "audio/decode.h"
#include "audio/features.h"
#include "audio/slice.h"
#include "core/error.h"

namespace troupe::audio {
namespace {

std::string temp_path(const std::string& name) { return ::testing::TempDir() + "troupe_audio_" + name; }

// A 5-s test song: a C-major chord, a 123-BPM kick and 48 weak partials spread from 100 Hz to
// 7 kHz, so that every mel band holds signal well above codec noise (an empty band's dB value
// is just the codec's noise floor). All of it is below 7.68 kHz, so every rate keeps it.
double song(double t) {
  double v = 0.0;
  for (double f : {261.6256, 329.6276, 391.9954}) v += 0.2 * std::sin(2 * M_PI * f * t);
  for (int k = 0; k < 48; ++k) v += 0.01 * std::sin(2 * M_PI * 100.0 * std::pow(70.0, k / 47.0) * t + k);
  const double since_kick = std::fmod(t, 60.0 / 123.0);
  v += 0.3 * std::exp(-since_kick / 0.05) * std::sin(2 * M_PI * 60.0 * since_kick);
  return v;
}

// Writes `frames` frames of song() to every channel (or a function of the channel).
void write_file(const std::string& path, int format, int sr, int channels, double seconds,
                const std::function<double(double, int)>& sample = [](double t, int) { return song(t); }) {
  SF_INFO info{};
  info.samplerate = sr;
  info.channels = channels;
  info.format = format;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  ASSERT_NE(f, nullptr) << sf_strerror(nullptr);
  const auto frames = static_cast<size_t>(seconds * sr);
  std::vector<float> data(frames * channels);
  for (size_t i = 0; i < frames; ++i) {
    for (int c = 0; c < channels; ++c) data[i * channels + c] = static_cast<float>(sample(double(i) / sr, c));
  }
  ASSERT_EQ(sf_writef_float(f, data.data(), static_cast<sf_count_t>(frames)), static_cast<sf_count_t>(frames));
  sf_close(f);
}

double max_abs_difference(const Matrix& a, const Matrix& b, size_t first_col, size_t last_col) {
  double worst = 0.0;
  for (size_t t = 0; t < std::min(a.rows, b.rows); ++t) {
    for (size_t c = first_col; c < last_col; ++c) worst = std::max(worst, std::abs(a(t, c) - b(t, c)));
  }
  return worst;
}

double mean_abs_difference(const Matrix& a, const Matrix& b, size_t first_col, size_t last_col) {
  double sum = 0.0;
  for (size_t t = 0; t < a.rows; ++t) {
    for (size_t c = first_col; c < last_col; ++c) sum += std::abs(a(t, c) - b(t, c));
  }
  return sum / static_cast<double>(a.rows * (last_col - first_col));
}

// The largest distance in frames between corresponding beats; SIZE_MAX if the counts differ.
size_t beat_shift(const Matrix& a, const Matrix& b) {
  std::vector<size_t> beats_a, beats_b;
  for (size_t t = 0; t < a.rows; ++t) {
    if (a(t, 34) != 0.0) beats_a.push_back(t);
    if (b(t, 34) != 0.0) beats_b.push_back(t);
  }
  if (beats_a.size() != beats_b.size()) return SIZE_MAX;
  size_t worst = 0;
  for (size_t i = 0; i < beats_a.size(); ++i) {
    worst = std::max(worst, beats_a[i] > beats_b[i] ? beats_a[i] - beats_b[i] : beats_b[i] - beats_a[i]);
  }
  return worst;
}

Matrix edge_features_of(const std::string& path) { return edge35_features(whole_file_slice(decode_file(path))); }

TEST(Decode, Pcm16WavIsScaledBy1Over32768AndMixedToMono) {
  const std::string path = temp_path("stereo.wav");
  write_file(path, SF_FORMAT_WAV | SF_FORMAT_PCM_16, 8000, 2, 0.01,
             [](double, int c) { return c == 0 ? 1024.0 / 32768 : 2048.0 / 32768; });
  const Audio a = decode_file(path);
  EXPECT_EQ(a.sample_rate, 8000);
  ASSERT_EQ(a.samples.size(), 80u);
  EXPECT_EQ(a.samples[0], 1536.0f / 32768.0f);
}

TEST(Decode, EightChannelsAverageToMono) {
  const std::string path = temp_path("eight.wav");
  write_file(path, SF_FORMAT_WAV | SF_FORMAT_FLOAT, 48000, 8, 0.01, [](double, int c) { return 0.1 * c; });
  const Audio a = decode_file(path);
  EXPECT_NEAR(a.samples[10], 0.35, 1e-6);
}

TEST(Slice, Pcm16RoundTripEqualsLibsndfileWriteThenRead) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.2f, 1.2f);
  std::vector<float> x(20000);
  for (float& v : x) v = u(rng);
  x[0] = 1.0f, x[1] = -1.0f, x[2] = 0.5f / 32768, x[3] = -0.5f / 32768, x[4] = 3.0f / 32768;
  // soundfile (what the reference slicers call) turns clipping on; so does this write.
  SF_INFO info{};
  info.samplerate = 44100;
  info.channels = 1;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  const std::string path = temp_path("pcm16.wav");
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  ASSERT_NE(f, nullptr);
  sf_command(f, SFC_SET_CLIPPING, nullptr, SF_TRUE);
  sf_write_float(f, x.data(), static_cast<sf_count_t>(x.size()));
  sf_close(f);
  const Audio back = decode_file(path);
  ASSERT_EQ(back.samples.size(), x.size());
  for (size_t i = 0; i < x.size(); ++i) ASSERT_EQ(pcm16_round_trip(x[i]), back.samples[i]) << i << ": " << x[i];
}

TEST(Slice, WindowsAreWholeFiveSecondSpansAtTheStride) {
  Audio a;
  a.sample_rate = 1000;
  a.samples.resize(12345);
  for (size_t i = 0; i < a.samples.size(); ++i) a.samples[i] = static_cast<float>(i % 100) / 128.0f;
  const std::vector<Audio> s = slice_windows(a, kSliceSeconds, 2.5);
  ASSERT_EQ(s.size(), 3u);  // starts 0, 2500, 5000; 7500 + 5000 > 12345
  EXPECT_EQ(s[2].samples.size(), 5000u);
  EXPECT_EQ(s[2].samples[0], a.samples[5000]);
  EXPECT_EQ(slice_windows(a, kSliceSeconds, 0.5).size(), 15u);  // starts 0 ... 7000
  EXPECT_EQ(slice_count(a, 4.0, 0.5), 17u);  // the paper's 4-s (120-frame) windows: starts 0 ... 8000
  EXPECT_EQ(slice_window(a, 16, 4.0, 0.5).samples[0], a.samples[8000]);
  a.samples.resize(4999);
  EXPECT_TRUE(slice_windows(a, kSliceSeconds, 0.5).empty());
  EXPECT_THROW(slice_count(a, 5.0, 0.0001), Error);
}

TEST(DecodeFormats, LosslessContainersGiveIdenticalFeatures) {
  const std::string wav = temp_path("song.wav"), flac = temp_path("song.flac");
  write_file(wav, SF_FORMAT_WAV | SF_FORMAT_PCM_16, 44100, 1, 5.0);
  write_file(flac, SF_FORMAT_FLAC | SF_FORMAT_PCM_16, 44100, 1, 5.0);
  const std::string stereo = temp_path("song_stereo.wav");
  write_file(stereo, SF_FORMAT_WAV | SF_FORMAT_PCM_16, 44100, 2, 5.0);
  const Matrix reference = edge_features_of(wav);
  EXPECT_EQ(edge_features_of(flac).data, reference.data);
  EXPECT_EQ(edge_features_of(stereo).data, reference.data);  // identical channels average to the same mono
}

// Tolerances stated in docs/audio.md, a few times above what this signal measures. Another
// rate only changes the resampler's transition band (measured: mean |ΔMFCC| 0.015, chroma and
// beats equal). Lossy codecs drop or add components tens of dB down, which an 80-dB-floored
// log-mel shows in full (measured: mean |ΔMFCC| 7-11, a beat moved by one frame), while chroma
// stays within 0.09.
TEST(DecodeFormats, LossyCodecsAndOtherRatesStayClose) {
  const std::string wav = temp_path("ref.wav");
  write_file(wav, SF_FORMAT_WAV | SF_FORMAT_PCM_16, 44100, 1, 5.0);
  const Matrix reference = edge_features_of(wav);
  struct Case {
    std::string name;
    int format, sr;
    double mean_env_tol, mean_mfcc_tol, chroma_tol;
    size_t beat_tol;  // frames a beat may move
  };
  const std::vector<Case> cases = {
      {"r22050.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 22050, 0.01, 0.1, 1e-3, 0},
      {"r48000.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 48000, 0.01, 0.1, 1e-3, 0},
      {"song.ogg", SF_FORMAT_OGG | SF_FORMAT_VORBIS, 44100, 0.5, 15.0, 0.15, 1},
      {"song.mp3", SF_FORMAT_MPEG | SF_FORMAT_MPEG_LAYER_III, 44100, 0.5, 15.0, 0.15, 1},
  };
  for (const Case& c : cases) {
    const std::string path = temp_path(c.name);
    write_file(path, c.format, c.sr, 1, 5.0);
    const Matrix f = edge_features_of(path);
    ASSERT_EQ(f.rows, reference.rows) << c.name;
    EXPECT_LE(mean_abs_difference(f, reference, 0, 1), c.mean_env_tol) << c.name << " envelope";
    EXPECT_LE(mean_abs_difference(f, reference, 1, 21), c.mean_mfcc_tol) << c.name << " MFCC";
    EXPECT_LE(max_abs_difference(f, reference, 21, 33), c.chroma_tol) << c.name << " chroma";
    EXPECT_LE(beat_shift(f, reference), c.beat_tol) << c.name << " beats";
  }
}

void expect_error_naming(const std::string& path) {
  try {
    decode_file(path);
    ADD_FAILURE() << "no error for " << path;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(DecodeErrors, EmptyFile) {
  const std::string path = temp_path("empty.wav");
  std::ofstream(path).close();
  expect_error_naming(path);
}

TEST(DecodeErrors, NonAudioBytes) {
  const std::string path = temp_path("notes.mp3");
  std::ofstream(path) << "these are not audio bytes, just some text pretending to be an mp3\n";
  expect_error_naming(path);
}

TEST(DecodeErrors, MissingFile) { expect_error_naming(temp_path("does_not_exist.flac")); }

TEST(DecodeErrors, ZeroLengthAudio) {
  const std::string path = temp_path("zero.wav");
  write_file(path, SF_FORMAT_WAV | SF_FORMAT_PCM_16, 44100, 1, 0.0);
  expect_error_naming(path);
}

TEST(DecodeErrors, NanAndInfiniteSamples) {
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    const std::string path = temp_path("nan.wav");
    write_file(path, SF_FORMAT_WAV | SF_FORMAT_FLOAT, 44100, 1, 0.1, [bad](double t, int) { return t > 0.05 ? bad : 0.1; });
    expect_error_naming(path);
  }
}

TEST(DecodeErrors, TruncatedFileGivesItsDecodablePartOrAnError) {
  const std::string full = temp_path("full.wav"), cut = temp_path("cut.wav");
  write_file(full, SF_FORMAT_WAV | SF_FORMAT_PCM_16, 44100, 1, 1.0);
  std::ifstream in(full, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  try {
    const Audio a = decode_file(cut);
    EXPECT_LE(a.samples.size(), 22050u);  // never more than what is on disk
    EXPECT_GT(a.samples.size(), 0u);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(cut), std::string::npos);
  }
  const std::string header_only = temp_path("header.wav");
  std::ofstream(header_only, std::ios::binary) << bytes.substr(0, 30);
  expect_error_naming(header_only);
}

TEST(DecodeFormats, EightKilohertzInputIsUpsampled) {
  const std::string path = temp_path("r8000.wav");
  write_file(path, SF_FORMAT_WAV | SF_FORMAT_PCM_16, 8000, 1, 5.0);
  const Matrix f = edge_features_of(path);
  EXPECT_EQ(f.rows, 151u);
  for (double v : f.data) ASSERT_TRUE(std::isfinite(v));
}

}  // namespace
}  // namespace troupe::audio
