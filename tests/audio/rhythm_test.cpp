// Onset peaks, tempo, beats and tempogram against librosa 0.9.2 goldens (lists must be equal).
#include <gtest/gtest.h>

#include "audio/beat.h"
#include "audio/features.h"
#include "audio/mel.h"
#include "audio/onset.h"
#include "audio/resample.h"
#include "audio/tempogram.h"
#include "golden.h"

namespace troupe::audio {
namespace {

using testing::golden_array;
using testing::golden_info;
using testing::golden_wav;
using testing::near_abs;
using testing::to_frames;

std::vector<double> golden_vector(const std::string& signal, const std::string& name) {
  return golden_array(signal, name).data;
}

TEST(OnsetDetect, EdgePeaksEqualGolden) {
  for (const std::string& signal : testing::kSignals) {
    const std::vector<double> env = golden_vector(signal, "edge_onset_env");
    EXPECT_EQ(onset_detect(env, kEdgeRate, kHop), to_frames(golden_info(signal, "edge")["peaks"])) << signal;
  }
}

TEST(Tempo, EdgeFallbackStartBpmEqualsGolden) {
  for (const std::string& signal : testing::kSignals) {
    EXPECT_DOUBLE_EQ(fallback_start_bpm(golden_wav(signal)), golden_info(signal, "edge")["start_bpm_fallback"].get<double>())
        << signal;
  }
}

TEST(BeatTrack, EdgeTempoAndBeatsEqualGolden) {
  for (const std::string& signal : testing::kSignals) {
    const nlohmann::json& info = golden_info(signal, "edge");
    const std::vector<double> env = golden_vector(signal, "edge_onset_env");
    const BeatTrack fallback = track_beats(env, kEdgeRate, kHop, info["start_bpm_fallback"].get<double>());
    EXPECT_DOUBLE_EQ(fallback.tempo_bpm, info["tempo"].get<double>()) << signal;
    EXPECT_EQ(fallback.beats, to_frames(info["beats"])) << signal;
    const BeatTrack at120 = track_beats(env, kEdgeRate, kHop, 120.0);
    EXPECT_DOUBLE_EQ(at120.tempo_bpm, info["tempo_start120"].get<double>()) << signal;
    EXPECT_EQ(at120.beats, to_frames(info["beats_start120"])) << signal;
  }
}

TEST(BeatTrack, BailandoTempoAndBeatsEqualGolden) {
  for (const std::string& signal : testing::kSignals) {
    const nlohmann::json& info = golden_info(signal, "tcdiff");
    const BeatTrack track = track_beats(golden_vector(signal, "tcd_onset_env"), kBailandoRate, kHop, 120.0);
    EXPECT_DOUBLE_EQ(track.tempo_bpm, info["tempo"].get<double>()) << signal;
    EXPECT_EQ(track.beats, to_frames(info["beats"])) << signal;
  }
}

TEST(Tempogram, BailandoMatchesGolden) {
  for (const std::string& signal : testing::kSoundingSignals) {
    const Matrix tg = tempogram(golden_vector(signal, "tcd_onset_env"), 384);
    EXPECT_EQ(tg.rows, 384u);
    EXPECT_TRUE(near_abs(tg.data, golden_vector(signal, "tcd_tempogram"), 1e-5)) << signal;
  }
}

// End to end from the wav: our own envelope feeds the tracker.
TEST(BeatTrack, EdgeBeatsFromWavEqualGolden) {
  for (const std::string& signal : testing::kSignals) {
    const BeatTrack track = edge_beats(golden_wav(signal));
    EXPECT_DOUBLE_EQ(track.tempo_bpm, golden_info(signal, "edge")["tempo"].get<double>()) << signal;
    EXPECT_EQ(track.beats, to_frames(golden_info(signal, "edge")["beats"])) << signal;
  }
}

}  // namespace
}  // namespace troupe::audio
