// Log-mel spectrogram, MFCC, delta and onset envelopes against librosa 0.9.2 goldens
// (tolerances of audio_features.md §6.4).
#include <gtest/gtest.h>

#include "audio/features.h"
#include "audio/hpss.h"
#include "audio/mel.h"
#include "audio/mfcc.h"
#include "audio/onset.h"
#include "audio/resample.h"
#include "golden.h"

namespace troupe::audio {
namespace {

using testing::golden_array;
using testing::golden_wav;
using testing::near_abs;

std::vector<float> golden_signal(const std::string& signal, const std::string& name) {
  const NpyArray a = golden_array(signal, name);
  return std::vector<float>(a.data.begin(), a.data.end());
}

std::vector<float> loaded(const std::string& signal, int sr) {
  const Audio audio = golden_wav(signal);
  return resample(audio.samples, audio.sample_rate, sr, kKaiserBest);
}

// The mel stage on librosa's own resampled signal: §6.4's 1e-3 dB.
TEST(LogMel, EdgeStageMatchesGolden) {
  for (const std::string& signal : testing::kSoundingSignals) {
    const Matrix db = log_mel_spectrogram(golden_signal(signal, "edge_y15360"), kEdgeRate, DbReference::kUnit);
    EXPECT_EQ(db.rows, 128u);
    EXPECT_EQ(db.cols, 151u);
    EXPECT_TRUE(near_abs(db.data, golden_array(signal, "edge_mel_db").data, 1e-3)) << signal;
  }
}

TEST(LogMel, BailandoStageRelativeToMaximumMatchesGolden) {
  for (const std::string& signal : testing::kSoundingSignals) {
    const Matrix db = log_mel_spectrogram(golden_signal(signal, "tcd_y30720"), kBailandoRate, DbReference::kMaximum);
    EXPECT_TRUE(near_abs(db.data, golden_array(signal, "tcd_mel_db_refmax").data, 1e-3)) << signal;
  }
}

// From the wav through our resampler. resampy's float32 accumulation leaves rounding noise
// (|Δy| ~ 1e-6) that dominates the quietest bands of a slice (60-80 dB below its peak), where
// it moves up to ~1% of the values by 1e-3 to 3e-3 dB; hence 5e-3 dB end to end.
TEST(LogMel, EndToEndFromWavMatchesGolden) {
  for (const std::string& signal : testing::kSoundingSignals) {
    EXPECT_TRUE(near_abs(log_mel_spectrogram(loaded(signal, kEdgeRate), kEdgeRate, DbReference::kUnit).data,
                         golden_array(signal, "edge_mel_db").data, 5e-3))
        << signal;
    EXPECT_TRUE(
        near_abs(log_mel_spectrogram(loaded(signal, kBailandoRate), kBailandoRate, DbReference::kMaximum).data,
                 golden_array(signal, "tcd_mel_db_refmax").data, 5e-3))
        << signal;
  }
}

TEST(Mfcc, EdgeMatchesGolden) {
  for (const std::string& signal : testing::kSignals) {
    const Matrix c = mfcc(log_mel_spectrogram(loaded(signal, kEdgeRate), kEdgeRate, DbReference::kUnit), kMfccCount);
    EXPECT_TRUE(near_abs(c.data, golden_array(signal, "edge_mfcc").data, 1e-2)) << signal;
  }
}

TEST(Mfcc, BailandoAndDeltaMatchGolden) {
  for (const std::string& signal : testing::kSignals) {
    const Matrix c =
        mfcc(log_mel_spectrogram(loaded(signal, kBailandoRate), kBailandoRate, DbReference::kMaximum), kMfccCount);
    EXPECT_TRUE(near_abs(c.data, golden_array(signal, "tcd_mfcc").data, 1e-2)) << signal;
    EXPECT_TRUE(near_abs(delta_width3(c).data, golden_array(signal, "tcd_mfcc_delta").data, 1e-2)) << signal;
  }
}

TEST(OnsetStrength, EdgeMeanMatchesGolden) {
  for (const std::string& signal : testing::kSignals) {
    const Matrix db = log_mel_spectrogram(loaded(signal, kEdgeRate), kEdgeRate, DbReference::kUnit);
    EXPECT_TRUE(near_abs(onset_strength(db, BandAggregate::kMean), golden_array(signal, "edge_onset_env").data, 1e-4))
        << signal;
  }
}

TEST(OnsetStrength, BailandoMedianOfGoldenPercussivePartMatchesGolden) {
  for (const std::string& signal : testing::kSoundingSignals) {
    const Matrix db = log_mel_spectrogram(golden_signal(signal, "tcd_y_perc"), kBailandoRate, DbReference::kUnit);
    EXPECT_TRUE(near_abs(onset_strength(db, BandAggregate::kMedian), golden_array(signal, "tcd_onset_env").data, 1e-4))
        << signal;
  }
}

}  // namespace
}  // namespace troupe::audio
