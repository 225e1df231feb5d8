// HPSS against librosa 0.9.2 goldens, and its median filter against a brute-force reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "audio/hpss.h"
#include "golden.h"

namespace troupe::audio {
namespace {

using testing::golden_array;
using testing::near_abs;

std::vector<float> golden_signal(const std::string& signal, const std::string& name) {
  const NpyArray a = golden_array(signal, name);
  return std::vector<float>(a.data.begin(), a.data.end());
}

// Brute force of scipy's "reflect" median: mirror the sequence with the edge sample repeated.
std::vector<float> brute_force_median(const std::vector<float>& x, size_t size) {
  const auto n = static_cast<int64_t>(x.size()), half = static_cast<int64_t>(size / 2);
  std::vector<float> out(x.size());
  for (int64_t t = 0; t < n; ++t) {
    std::vector<float> w;
    for (int64_t i = t - half; i <= t + half; ++i) {
      int64_t j = i;
      while (j < 0 || j >= n) j = j < 0 ? -j - 1 : 2 * n - j - 1;
      w.push_back(x[j]);
    }
    std::nth_element(w.begin(), w.begin() + half, w.end());
    out[t] = w[half];
  }
  return out;
}

TEST(MedianFilter, EqualsBruteForceReflectMedian) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (size_t n : {1u, 5u, 20u, 31u, 200u}) {
    std::vector<float> x(n);
    for (float& v : x) v = u(rng);
    x[n / 2] = x[0];  // a duplicate value exercises equal-key removal
    std::vector<float> out(n);
    median_filter_reflect(x.data(), out.data(), n, 31);
    EXPECT_EQ(out, brute_force_median(x, 31)) << "n = " << n;
    for (float& v : x) v = std::floor(v * 4.0f) / 4.0f;  // mostly ties
    median_filter_reflect(x.data(), out.data(), n, 31);
    EXPECT_EQ(out, brute_force_median(x, 31)) << "ties, n = " << n;
  }
}

TEST(Hpss, HarmonicAndPercussivePartsMatchGolden) {
  for (const std::string& signal : testing::kSoundingSignals) {
    const HarmonicPercussive parts = hpss(golden_signal(signal, "tcd_y30720"));
    EXPECT_TRUE(near_abs(testing::to_doubles(parts.harmonic), golden_array(signal, "tcd_y_harm").data, 1e-5)) << signal;
    EXPECT_TRUE(near_abs(testing::to_doubles(parts.percussive), golden_array(signal, "tcd_y_perc").data, 1e-5)) << signal;
  }
}

TEST(Hpss, PartsSumToTheInputAndAToneIsHarmonic) {
  const std::vector<float> y = golden_signal("a440", "tcd_y30720");
  const HarmonicPercussive parts = hpss(y);
  double worst_sum = 0.0, worst_percussive = 0.0;
  for (size_t i = 0; i < y.size(); ++i) {
    worst_sum = std::max(worst_sum, std::abs(static_cast<double>(parts.harmonic[i]) + parts.percussive[i] - y[i]));
    if (i > 30720 && i < y.size() - 30720) worst_percussive = std::max(worst_percussive, std::abs(double(parts.percussive[i])));
  }
  EXPECT_LT(worst_sum, 1e-5);
  EXPECT_LT(worst_percussive, 1e-3);  // the 0.5-amplitude tone stays out of the percussive part mid-slice
}

}  // namespace
}  // namespace troupe::audio
