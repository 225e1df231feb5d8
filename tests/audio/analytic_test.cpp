// Values derivable by hand (audio_features.md §6.3), on signals synthesised here.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "audio/beat.h"
#include "audio/chroma.h"
#include "audio/cqt.h"
#include "audio/features.h"
#include "audio/mel.h"
#include "audio/mfcc.h"
#include "audio/onset.h"
#include "audio/resample.h"
#include "audio/slice.h"
#include "audio/tempogram.h"
#include "audio/tuning.h"

namespace troupe::audio {
namespace {

constexpr int kNative = 44100;

Audio synthesise(double seconds, int sr, const std::function<double(double)>& f) {
  Audio a;
  a.sample_rate = sr;
  a.samples.resize(static_cast<size_t>(seconds * sr));
  for (size_t i = 0; i < a.samples.size(); ++i) a.samples[i] = static_cast<float>(f(static_cast<double>(i) / sr));
  return whole_file_slice(a);  // PCM16, as every slice is
}

Audio tone(double hz, double amplitude = 0.5) {
  return synthesise(5.0, kNative, [=](double t) { return amplitude * std::sin(2 * M_PI * hz * t); });
}

Audio triad(const std::vector<double>& hz) {
  return synthesise(5.0, kNative, [=](double t) {
    double v = 0.0;
    for (double f : hz) v += 0.3 * std::sin(2 * M_PI * f * t);
    return v;
  });
}

// 20-ms 1-kHz bursts with a 3-ms decay every 0.5 s from 0.25 s (the golden click120 recipe).
Audio clicks(double first = 0.25, double period = 0.5) {
  return synthesise(5.0, kNative, [=](double t) {
    if (t < first) return 0.0;
    const double since = std::fmod(t - first, period);
    return since < 0.02 ? 0.8 * std::exp(-since / 0.003) * std::sin(2 * M_PI * 1000.0 * since) : 0.0;
  });
}

std::vector<float> at_rate(const Audio& a, int sr) { return resample(a.samples, a.sample_rate, sr, kKaiserBest); }

size_t argmax_column(const Matrix& m, size_t t) {
  size_t best = 0;
  for (size_t r = 1; r < m.rows; ++r) {
    if (m(r, t) > m(best, t)) best = r;
  }
  return best;
}

TEST(Analytic, FrameCountsOfAFiveSecondSlice) {
  const Audio a = tone(440.0);
  EXPECT_EQ(edge35_features(a).rows, 151u);  // 1 + floor(76800 / 512)
  const Matrix b = bailando438_features(a);
  EXPECT_EQ(b.rows, 301u);  // 1 + floor(153600 / 512)
  const Matrix packed = pack_pairs(b);
  EXPECT_EQ(packed.rows, 150u);
  EXPECT_EQ(packed.cols, 876u);
}

TEST(Analytic, EdgeSilence) {
  const Matrix f = edge35_features(synthesise(5.0, kNative, [](double) { return 0.0; }));
  const double floor_db = 10.0 * std::log10(static_cast<double>(1e-10f));  // -100 dB (float32 amin)
  for (size_t t = 0; t < f.rows; ++t) {
    EXPECT_EQ(f(t, 0), 0.0);
    EXPECT_NEAR(f(t, 1), std::sqrt(128.0) * floor_db, 1e-9);
    EXPECT_NEAR(f(t, 1), -1131.371, 1e-3);
    for (size_t c = 2; c < kEdgeDims; ++c) EXPECT_NEAR(f(t, c), 0.0, 1e-9) << c;  // MFCC 1-19, CENS, peaks, beats
  }
}

TEST(Analytic, BailandoSilenceIsAllZero) {
  const Matrix f = bailando438_features(synthesise(5.0, kNative, [](double) { return 0.0; }));
  for (double v : f.data) ASSERT_NEAR(v, 0.0, 1e-4);
}

TEST(Analytic, DecibelFloorIsEightyBelowTheSliceMaximum) {
  const Matrix db = log_mel_spectrogram(at_rate(tone(440.0), kEdgeRate), kEdgeRate, DbReference::kUnit);
  const auto [lo, hi] = std::minmax_element(db.data.begin(), db.data.end());
  EXPECT_NEAR(*hi - *lo, 80.0, 1e-9);
  EXPECT_NEAR(*hi, 35.41, 0.01);
}

TEST(Analytic, MelBankEdgesAndAreas) {
  for (auto [sr, first, second] : {std::tuple{15360.0, 23.076, 46.152}, std::tuple{30720.0, 28.286, 56.572}}) {
    const double top = hz_to_mel_slaney(sr / 2);
    EXPECT_NEAR(mel_to_hz_slaney(top / 129.0), first, 1e-3);
    EXPECT_NEAR(mel_to_hz_slaney(2 * top / 129.0), second, 1e-3);
    const Matrix bank = mel_filterbank(sr, 2048, 128);
    for (size_t m = 0; m < bank.rows; ++m) {
      double area = 0.0;
      for (size_t k = 0; k < bank.cols; ++k) area += bank(m, k) * sr / 2048;
      EXPECT_GE(area, 0.98) << m;
      EXPECT_LE(area, 1.03) << m;
    }
  }
  EXPECT_DOUBLE_EQ(hz_to_mel_slaney(1000.0), 15.0);
  EXPECT_NEAR(mel_to_hz_slaney(hz_to_mel_slaney(5000.0)), 5000.0, 1e-9);
}

TEST(Analytic, MfccOfAConstantFrameIsScaledDc) {
  Matrix db(128, 3, -12.5);
  const Matrix c = mfcc(db, 20);
  for (size_t t = 0; t < 3; ++t) {
    EXPECT_NEAR(c(0, t), std::sqrt(128.0) * -12.5, 1e-9);
    for (size_t k = 1; k < 20; ++k) EXPECT_NEAR(c(k, t), 0.0, 1e-9);
  }
}

TEST(Analytic, DeltaOfARampIsItsSlope) {
  Matrix ramp(1, 6);
  for (size_t t = 0; t < 6; ++t) ramp(0, t) = 3.0 * t - 1.0;
  for (double v : delta_width3(ramp).data) EXPECT_DOUBLE_EQ(v, 3.0);
}

TEST(Analytic, OnsetAppearsOneFrameAfterItsHop) {
  // A click at 0.25 s: sample 3840 at 15360 Hz (frame 7 + 1) and 7680 at 30720 Hz (frame 15 + 1).
  const Audio a = clicks(0.25, 10.0);
  for (auto [sr, first] : {std::pair{kEdgeRate, 8u}, std::pair{kBailandoRate, 16u}}) {
    const std::vector<double> env =
        onset_strength(log_mel_spectrogram(at_rate(a, sr), sr, DbReference::kUnit), BandAggregate::kMean);
    for (size_t t = 0; t < first; ++t) EXPECT_EQ(env[t], 0.0) << sr << " frame " << t;
    EXPECT_GT(env[first], 1.0) << sr;
  }
}

TEST(Analytic, ClickTrainPeaksBeatsAndTempo) {
  const Audio a = clicks();
  const std::vector<float> y = at_rate(a, kEdgeRate);
  const std::vector<double> env = onset_strength(log_mel_spectrogram(y, kEdgeRate, DbReference::kUnit), BandAggregate::kMean);
  // No local-maximum test at 15360 Hz: the click frame and the next both fire.
  std::vector<size_t> expected_peaks, expected_beats;
  for (size_t k = 0; k < 10; ++k) {
    expected_peaks.insert(expected_peaks.end(), {8 + 15 * k, 9 + 15 * k});
    if (k < 9) expected_beats.push_back(8 + 15 * k);  // the final click's beat is trimmed
  }
  EXPECT_EQ(onset_detect(env, kEdgeRate, kHop), expected_peaks);
  const BeatTrack track = track_beats(env, kEdgeRate, kHop, 120.0);
  EXPECT_DOUBLE_EQ(track.tempo_bpm, 120.0);  // period 15 frames at 30 fps
  EXPECT_EQ(track.beats, expected_beats);
}

TEST(Analytic, ClickTrainTempogramPeaksAtThePeriod) {
  const std::vector<float> y = at_rate(clicks(), kBailandoRate);
  const std::vector<double> env = onset_strength(log_mel_spectrogram(y, kBailandoRate, DbReference::kUnit), BandAggregate::kMean);
  const Matrix tg = tempogram(env, 384);
  const size_t mid = 150;
  EXPECT_DOUBLE_EQ(tg(0, mid), 1.0);
  size_t strongest = 1;
  for (size_t lag = 1; lag < 60; ++lag) {
    if (tg(lag, mid) > tg(strongest, mid)) strongest = lag;
  }
  EXPECT_EQ(strongest, 30u);  // 0.5 s at 60 fps
  EXPECT_EQ(track_beats(env, kBailandoRate, kHop, 120.0).tempo_bpm, 120.0);
}

TEST(Analytic, PureToneChromaIsItsPitchClass) {
  const std::vector<float> y = at_rate(tone(440.0), kEdgeRate);
  const Matrix cens = chroma_cens(y, kEdgeRate);
  size_t at_a = 0;
  for (size_t t = 0; t < cens.cols; ++t) at_a += std::abs(cens(9, t) - 1.0) < 1e-6;
  EXPECT_GT(at_a, cens.cols * 7 / 10);  // steady-state frames are exactly e_A
  const Matrix chroma = chroma_cqt(y, kEdgeRate);
  EXPECT_EQ(argmax_column(chroma, 75), 9u);
  EXPECT_DOUBLE_EQ(chroma(9, 75), 1.0);
}

TEST(Analytic, MajorTriadCensIsEqualOnItsThreeNotes) {
  const Matrix cens = chroma_cens(at_rate(triad({261.6256, 329.6276, 391.9954}), kEdgeRate), kEdgeRate);
  const double expected = 1.0 / std::sqrt(3.0);
  for (size_t c = 0; c < 12; ++c) {
    const bool in_chord = c == 0 || c == 4 || c == 7;
    EXPECT_NEAR(cens(c, 75), in_chord ? expected : 0.0, 1e-6) << c;
  }
}

TEST(Analytic, CensColumnsHaveUnitNormOrAreZero) {
  const Matrix cens = chroma_cens(at_rate(clicks(), kEdgeRate), kEdgeRate);
  for (size_t t = 0; t < cens.cols; ++t) {
    double ss = 0.0;
    for (size_t c = 0; c < 12; ++c) ss += cens(c, t) * cens(c, t);
    EXPECT_TRUE(ss == 0.0 || std::abs(ss - 1.0) < 1e-9) << t;
  }
}

TEST(Analytic, CqtPeaksWhereTheToneIsAndTuningIsOnTheGrid) {
  const std::vector<float> y = at_rate(tone(440.0), kEdgeRate);
  const double tuning = estimate_tuning(y, kEdgeRate, kCqtBinsPerOctave);
  EXPECT_GE(tuning, -0.5);
  EXPECT_LT(tuning, 0.5);
  EXPECT_NEAR(tuning * 100.0, std::round(tuning * 100.0), 1e-9);
  const Matrix c = cqt_magnitude(y, kEdgeRate, tuning);
  const double expected_bin = 36.0 * std::log2(440.0 / 32.70319566257483) - tuning;  // 135 - tuning
  EXPECT_EQ(static_cast<double>(argmax_column(c, 75)), std::round(expected_bin));
}

}  // namespace
}  // namespace troupe::audio
