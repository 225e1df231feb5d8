// Tuning, CQT and chroma against librosa 0.9.2 goldens.
#include <gtest/gtest.h>

#include <algorithm>

#include "audio/chroma.h"
#include "audio/cqt.h"
#include "audio/features.h"
#include "audio/tuning.h"
#include "golden.h"

namespace troupe::audio {
namespace {

using testing::golden_array;
using testing::golden_info;
using testing::near_abs;
using testing::near_rel;

std::vector<float> golden_signal(const std::string& signal, const std::string& name) {
  const NpyArray a = golden_array(signal, name);
  return std::vector<float>(a.data.begin(), a.data.end());
}

TEST(Tuning, EdgeEstimateEqualsGolden) {
  for (const std::string& signal : testing::kSoundingSignals) {
    EXPECT_DOUBLE_EQ(estimate_tuning(golden_signal(signal, "edge_y15360"), kEdgeRate, kCqtBinsPerOctave),
                     golden_info(signal, "edge")["tuning_bins36"].get<double>())
        << signal;
  }
}

TEST(Tuning, BailandoHarmonicEstimateEqualsGolden) {
  for (const std::string& signal : testing::kSoundingSignals) {
    EXPECT_DOUBLE_EQ(estimate_tuning(golden_signal(signal, "tcd_y_harm"), kBailandoRate, kCqtBinsPerOctave),
                     golden_info(signal, "tcdiff")["tuning_harm_bins36"].get<double>())
        << signal;
  }
}

// §6.4: relative 1e-4. Bins far below the slice's peak are pure leakage and carry float32
// noise of librosa's complex64 pipeline, so values under 1e-6 of the peak get that as an
// absolute floor.
TEST(Cqt, EdgeMagnitudeMatchesGolden) {
  for (const std::string& signal : testing::kSoundingSignals) {
    const double tuning = golden_info(signal, "edge")["tuning_bins36"].get<double>();
    const Matrix c = cqt_magnitude(golden_signal(signal, "edge_y15360"), kEdgeRate, tuning);
    const std::vector<double> expected = golden_array(signal, "edge_cqt_mag").data;
    const double peak = *std::max_element(expected.begin(), expected.end());
    EXPECT_EQ(c.rows, 252u);
    EXPECT_TRUE(near_rel(c.data, expected, 1e-4, 1e-6 * peak)) << signal;
  }
}

TEST(Chroma, EdgeCensMatchesGolden) {
  for (const std::string& signal : testing::kSignals) {
    const std::vector<float> y = signal == "silence" ? std::vector<float>(76800, 0.0f) : golden_signal(signal, "edge_y15360");
    EXPECT_TRUE(near_abs(chroma_cens(y, kEdgeRate).data, golden_array(signal, "edge_chroma_cens").data, 1e-4)) << signal;
  }
}

TEST(Chroma, BailandoChromaCqtOfHarmonicMatchesGolden) {
  for (const std::string& signal : testing::kSoundingSignals) {
    EXPECT_TRUE(near_abs(chroma_cqt(golden_signal(signal, "tcd_y_harm"), kBailandoRate).data,
                         golden_array(signal, "tcd_chroma_cqt").data, 1e-4))
        << signal;
  }
}

}  // namespace
}  // namespace troupe::audio
