// The assembled 35-d and 438-d arrays against librosa 0.9.2 goldens, and the 60 -> 30 fps packing.
#include <gtest/gtest.h>
#include <sndfile.h>

#include "audio/chroma.h"
#include "audio/features.h"
#include "audio/mfcc.h"
#include "audio/resample.h"
#include "core/error.h"
#include "golden.h"

namespace troupe::audio {
namespace {

using testing::golden_array;
using testing::golden_wav;

// Per-column tolerances of §6.4 for the EDGE layout [env, mfcc20, cens12, peak, beat].
double edge_tolerance(size_t column) {
  if (column == 0) return 1e-4;
  if (column <= 20) return 1e-2;
  if (column <= 32) return 1e-4;
  return 0.0;  // one-hot columns must be equal
}

// Bailando layout [mfcc20, delta20, chroma12, env, beat, tempogram384]. The percussive envelope
// gets 2e-4 end to end: from librosa's own 30720-Hz signal it is within 6.5e-5 (and the onset
// stage alone within §6.4's 1e-4, see OnsetStrength.*), but resampy's float32 rounding noise,
// which our double-precision resampler does not reproduce, leaks into the median over bands.
double bailando_tolerance(size_t column) {
  if (column < 40) return 1e-2;
  if (column < 52) return 1e-4;
  if (column == 52) return 2e-4;
  if (column == 53) return 0.0;
  return 1e-5;
}

template <typename Tolerance>
void expect_columns_near(const Matrix& actual, const NpyArray& expected, Tolerance tolerance, const std::string& what) {
  ASSERT_EQ(expected.shape.size(), 2u);
  ASSERT_EQ(actual.rows, expected.shape[0]) << what;
  ASSERT_EQ(actual.cols, expected.shape[1]) << what;
  for (size_t c = 0; c < actual.cols; ++c) {
    double worst = 0.0;
    size_t worst_row = 0;
    for (size_t r = 0; r < actual.rows; ++r) {
      const double d = std::abs(actual(r, c) - expected.data[r * actual.cols + c]);
      if (!(d <= worst)) {
        worst = d;
        worst_row = r;
      }
    }
    EXPECT_LE(worst, tolerance(c)) << what << " column " << c << " row " << worst_row;
  }
}

TEST(Edge35, SliceFeaturesMatchGolden) {
  for (const std::string& signal : testing::kSignals) {
    const Matrix f = slice_features(golden_wav(signal), FeatureSet::kEdge35);
    expect_columns_near(f, golden_array(signal, "edge_feature35"), edge_tolerance, signal);
  }
}

// edge35 feeds one STFT to both the mel spectrogram and piptrack's tuning estimate; its chroma
// must be exactly that of the stand-alone path, which transforms the signal again.
TEST(Edge35, SharedStftGivesTheStandAloneChroma) {
  for (const std::string& signal : testing::kSoundingSignals) {
    const Audio audio = golden_wav(signal);
    const Matrix f = edge35_features(audio);
    const Matrix cens = chroma_cens(resample(audio.samples, audio.sample_rate, kEdgeRate, kKaiserBest), kEdgeRate);
    ASSERT_EQ(cens.cols, f.rows) << signal;
    for (size_t c = 0; c < kChromaCount; ++c) {
      for (size_t t = 0; t < f.rows; ++t) ASSERT_EQ(f(t, 1 + kMfccCount + c), cens(c, t)) << signal << " chroma " << c << " frame " << t;
    }
  }
}

TEST(Bailando438, SliceFeaturesMatchGolden) {
  for (const std::string& signal : testing::kSignals) {
    const Matrix f = slice_features(golden_wav(signal), FeatureSet::kBailando438);
    expect_columns_near(f, golden_array(signal, "tcd_feature438"), bailando_tolerance, signal);
  }
}

TEST(FileFeatures, WholeFileIsOneSliceWithAllFrames) {
  const std::string path = testing::golden_dir() + "/mix.wav";
  const Matrix f = file_features(path, FeatureSet::kEdge35);
  EXPECT_EQ(f.rows, 151u);  // every frame, not EDGE's 150
  EXPECT_EQ(f.data, edge35_features(golden_wav("mix")).data);
  EXPECT_EQ(file_features(path, FeatureSet::kBailando438).cols, 438u);
  const BeatTrack beats = file_beats(testing::golden_dir() + "/click120.wav");
  EXPECT_EQ(beats.tempo_bpm, 120.0);
  EXPECT_EQ(beats.beats, testing::to_frames(testing::golden_info("click120", "edge")["beats"]));
}

TEST(FileFeatures, TooShortFileIsRefusedNamingIt) {
  const std::string path = ::testing::TempDir() + "troupe_audio_short.wav";
  const Audio wav = golden_wav("click120");
  SF_INFO info{};
  info.samplerate = wav.sample_rate;
  info.channels = 1;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  ASSERT_NE(f, nullptr);
  sf_write_float(f, wav.samples.data(), 1000);  // 23 ms
  sf_close(f);
  for (FeatureSet set : {FeatureSet::kEdge35, FeatureSet::kBailando438}) {
    try {
      file_features(path, set);
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path + ": too short", 0), 0u) << e.what();
    }
  }
}

TEST(PackPairs, ConcatenatesConsecutiveFramesAndDropsTheOddOne) {
  Matrix m(5, 2);
  for (size_t i = 0; i < m.data.size(); ++i) m.data[i] = static_cast<double>(i);
  const Matrix p = pack_pairs(m);
  ASSERT_EQ(p.rows, 2u);
  ASSERT_EQ(p.cols, 4u);
  EXPECT_EQ(p.data, (std::vector<double>{0, 1, 2, 3, 4, 5, 6, 7}));
}

TEST(AistStartBpm, ParsesMusicIdsLikeEdge) {
  EXPECT_EQ(aist_start_bpm("gBR_sBM_cAll_d04_mBR0_ch01"), 80.0);
  EXPECT_EQ(aist_start_bpm("gHO_sFM_cAll_d20_mHO5_ch13"), 135.0);
  EXPECT_EQ(aist_start_bpm("gJB_sBM_cAll_d07_mJB3_ch02_slice4"), 110.0);
  EXPECT_EQ(aist_start_bpm("my_song"), std::nullopt);
  EXPECT_EQ(aist_start_bpm("a_b_c_d_mXX1"), std::nullopt);
}

TEST(FeatureSet, ParsesNamesAndRejectsOthers) {
  EXPECT_EQ(parse_feature_set("edge35"), FeatureSet::kEdge35);
  EXPECT_EQ(feature_dims(parse_feature_set("bailando438")), 438u);
  EXPECT_THROW(parse_feature_set("jukebox"), Error);
}

}  // namespace
}  // namespace troupe::audio
