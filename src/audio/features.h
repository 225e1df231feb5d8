#pragma once
// The two music feature sets, computed per slice exactly as their reference pipelines do.
//
//  * edge35 (the TCDiff paper, EDGE's "baseline" extractor): 30 fps at 15360 Hz, hop 512.
//    Columns [onset env, 20 MFCC, 12 chroma CENS (C..B), peak one-hot, beat one-hot].
//  * bailando438 (the official TCDiff code, Bailando's order): 60 fps at 30720 Hz, hop 512.
//    Columns [20 MFCC (dB re max), 20 ΔMFCC, 12 chroma_cqt of the HPSS harmonic part,
//    percussive onset env (median), beat one-hot, 384-lag tempogram].
//
// Both return every frame of the slice, T = 1 + floor(N/512) rows at the feature rate; the
// 5-s training/inference pipelines then keep 150 (edge35) or pack 300 (bailando438) of them.
#include <optional>
#include <string>
#include <vector>

#include "audio/beat.h"
#include "audio/decode.h"
#include "audio/matrix.h"

namespace troupe::audio {

enum class FeatureSet { kEdge35, kBailando438 };

constexpr int kEdgeRate = 15360;
constexpr int kBailandoRate = 30720;
constexpr int kTempoFallbackRate = 22050;  // librosa.load's default, used by EDGE's start_bpm fallback
constexpr size_t kEdgeDims = 35;
constexpr size_t kBailandoDims = 438;
constexpr size_t kBailandoTempogramLags = 384;
constexpr size_t kEdgeSliceFrames = 150;  // EDGE keeps the first 5·30 frames of a 5-s slice

FeatureSet parse_feature_set(const std::string& name);  // "edge35" | "bailando438"
size_t feature_dims(FeatureSet set);

// EDGE's _get_tempo: AIST++ music ids (5th "_" field, e.g. mBR0) carry their BPM.
std::optional<double> aist_start_bpm(const std::string& file_stem);

// EDGE's fallback start_bpm: librosa.beat.tempo of the slice reloaded at 22050 Hz.
double fallback_start_bpm(const Audio& slice);

// frames × 35. start_bpm defaults to fallback_start_bpm(slice).
Matrix edge35_features(const Audio& slice, std::optional<double> start_bpm = std::nullopt);
// frames × 438.
Matrix bailando438_features(const Audio& slice);

// One slice (slice.h) as the reference pipelines store it: edge35 keeps its first 150 frames
// (EDGE's audio_feature[:5 * FPS]), bailando438 all of them (301 for 5 s). start_bpm is EDGE's
// (from an AIST++ name, otherwise the fallback) and unused by bailando438.
Matrix slice_features(const Audio& slice, FeatureSet set, std::optional<double> start_bpm = std::nullopt);

// TCDiff's 60 → 30 fps packing: drops a trailing odd frame and concatenates frames 2k and
// 2k+1 into row k: (T, 438) -> (floor(T/2), 876).
Matrix pack_pairs(const Matrix& features);

// Tempo and beats as EDGE derives them for a slice: onset envelope at 15360 Hz, start_bpm as
// given (AIST++ name) or by the fallback, Ellis DP at 30 fps. Beat frame f is at f / 30 s.
BeatTrack edge_beats(const Audio& slice, std::optional<double> start_bpm = std::nullopt);
constexpr double kEdgeFps = static_cast<double>(kEdgeRate) / 512.0;

// Whole-file mode: the decoded file is one PCM16 slice (slice.h), so its features are computed
// exactly as a slice's, over all T = 1 + floor(N/512) frames at the feature rate. EDGE's
// start_bpm comes from the file name when it is an AIST++ name. Every error names the file.
Matrix file_features(const std::string& path, FeatureSet set);
BeatTrack file_beats(const std::string& path);

// Shorter files are refused: below a few STFT frames the CQT's octave decimation and the delta
// have nothing to work on.
constexpr double kMinWholeFileSeconds = 0.1;

// bailando438's HPSS holds the whole spectrogram (~0.1 GB per minute of audio); longer files
// are refused with an error rather than risking the machine's memory.
constexpr double kMaxBailandoWholeFileSeconds = 20 * 60;

}  // namespace troupe::audio
