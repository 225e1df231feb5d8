// The resampy kaiser_best/kaiser_fast port: golden outputs of librosa.load(sr=...) and the
// resampler's analytic properties.
#include <gtest/gtest.h>

#include <cmath>

#include "audio/features.h"
#include "audio/resample.h"
#include "golden.h"

namespace troupe::audio {
namespace {

using testing::golden_array;
using testing::golden_wav;
using testing::near_abs;
using testing::to_doubles;

TEST(KaiserTable, MatchesItsDefinitionAtAnalyticPoints) {
  const std::vector<double> h = kaiser_half_window(kKaiserBest);
  ASSERT_EQ(h.size(), 50u * 8192u + 1u);  // 409 601-tap filter, right wing
  EXPECT_DOUBLE_EQ(h[0], kKaiserBest.rolloff);  // sinc(0) = 1, window centre = 1
  // The window's last tap is 1/I0(beta); scipy.special.i0(12.984585250325) = 48717.65623706573.
  const double x = kKaiserBest.rolloff * 50;
  const double sinc_end = std::sin(M_PI * x) / (M_PI * x);
  EXPECT_NEAR(h.back() / (kKaiserBest.rolloff * sinc_end) * 48717.65623706573, 1.0, 1e-12);
  // Halfway along the wing (25 zero crossings): rho·sinc(rho·25)·I0(beta·sqrt(0.75))/I0(beta),
  // with scipy.special.i0(12.984585250325 * sqrt(0.75)) = 9207.23838213732.
  const size_t mid = h.size() / 2;
  const double y = kKaiserBest.rolloff * 25;
  EXPECT_NEAR(h[mid], kKaiserBest.rolloff * std::sin(M_PI * y) / (M_PI * y) * 9207.23838213732 / 48717.65623706573, 1e-15);
}

TEST(Resample, MatchesLibrosaLoadAt15360And30720) {
  for (const std::string& signal : testing::kSoundingSignals) {
    const Audio audio = golden_wav(signal);
    EXPECT_TRUE(near_abs(to_doubles(resample(audio.samples, audio.sample_rate, kEdgeRate, kKaiserBest)),
                         golden_array(signal, "edge_y15360").data, 2e-6))
        << signal << " at 15360 Hz";
    EXPECT_TRUE(near_abs(to_doubles(resample(audio.samples, audio.sample_rate, kBailandoRate, kKaiserBest)),
                         golden_array(signal, "tcd_y30720").data, 2e-6))
        << signal << " at 30720 Hz";
  }
}

TEST(Resample, OutputLengthIsCeilOfRatio) {
  const std::vector<float> x(44101, 0.0f);
  EXPECT_EQ(resample(x, 44100, 15360, kKaiserBest).size(), 15361u);  // ceil(15360.348...)
  EXPECT_EQ(resample(x, 44100, 22050, kKaiserBest).size(), 22051u);  // ceil(22050.5)
  EXPECT_EQ(resample(std::vector<float>(7, 1.0f), 2, 1, kKaiserFast).size(), 4u);
}

TEST(Resample, KeepsDcAndInBandSinusoidAmplitude) {
  const int sr_in = 44100, sr_out = 15360;
  std::vector<float> dc(sr_in, 0.5f), tone(sr_in);
  const double hz = 0.75 * sr_out / 2;  // 5760 Hz, below 0.8 x the target Nyquist: 8 samples per 3 periods
  for (int i = 0; i < sr_in; ++i) tone[i] = static_cast<float>(std::sin(2 * M_PI * hz * i / sr_in));
  const std::vector<float> dc_out = resample(dc, sr_in, sr_out, kKaiserBest);
  const std::vector<float> tone_out = resample(tone, sr_in, sr_out, kKaiserBest);
  // Amplitude by projection on the expected sinusoid over whole periods (8000 samples).
  double sin_part = 0.0, cos_part = 0.0;
  for (size_t i = 2000; i < 10000; ++i) {
    EXPECT_NEAR(dc_out[i], 0.5, 1e-4) << i;
    const double phase = 2 * M_PI * hz * static_cast<double>(i) / sr_out;
    sin_part += tone_out[i] * std::sin(phase);
    cos_part += tone_out[i] * std::cos(phase);
  }
  EXPECT_NEAR(std::hypot(sin_part, cos_part) * 2.0 / 8000.0, 1.0, 1e-3);
}

TEST(Resample, UnusualRatesUseTheSameKernelAsCachedPhases) {
  // 44101 -> 15360 has 15360 phases (built per output); compare with 44100 -> 15360 on a
  // slowly varying signal, where a 23 ppm rate change is invisible.
  std::vector<float> a(44100), b(44101);
  for (size_t i = 0; i < a.size(); ++i) a[i] = static_cast<float>(std::sin(2 * M_PI * 3.0 * i / 44100.0));
  for (size_t i = 0; i < b.size(); ++i) b[i] = static_cast<float>(std::sin(2 * M_PI * 3.0 * i / 44101.0));
  const std::vector<float> ya = resample(a, 44100, 15360, kKaiserBest), yb = resample(b, 44101, 15360, kKaiserBest);
  for (size_t i = 1000; i < 14000; ++i) EXPECT_NEAR(ya[i], yb[i], 1e-4) << i;
}

}  // namespace
}  // namespace troupe::audio
