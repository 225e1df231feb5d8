#include "audio/features.h"

#include <algorithm>
#include <cmath>

#include "audio/chroma.h"
#include "audio/cqt.h"
#include "audio/hpss.h"
#include "audio/mel.h"
#include "audio/mfcc.h"
#include "audio/onset.h"
#include "audio/resample.h"
#include "audio/slice.h"
#include "audio/tempogram.h"
#include "audio/tuning.h"
#include "core/error.h"

namespace troupe::audio {

namespace {

constexpr double kDefaultStartBpm = 120.0;

std::vector<float> load_at(const Audio& slice, int sr) {
  return resample(slice.samples, slice.sample_rate, sr, kKaiserBest);
}

std::vector<double> one_hot(const std::vector<size_t>& frames, size_t count) {
  std::vector<double> v(count, 0.0);
  for (size_t f : frames) v.at(f) = 1.0;
  return v;
}

// Writes rows of `block` (features × frames) into columns [first, first + rows) of `out`.
void put_rows_as_columns(Matrix& out, size_t first, const Matrix& block) {
  for (size_t r = 0; r < block.rows; ++r) {
    for (size_t t = 0; t < out.rows; ++t) out(t, first + r) = block(r, t);
  }
}

void put_column(Matrix& out, size_t column, const std::vector<double>& values) {
  for (size_t t = 0; t < out.rows; ++t) out(t, column) = values[t];
}

struct EdgeRhythm {
  std::vector<float> y;
  Matrix log_mel;
  std::vector<double> env;
};

static_assert(kTuningFftSize == kMelFftSize && kTuningHop == kHop, "piptrack and the mel spectrogram share one STFT");

// The 15360-Hz signal, its log-mel spectrogram and onset envelope. `pitches`, when given, sees
// every frame of the mel spectrogram's STFT: librosa's piptrack (chroma_cens's tuning estimate)
// transforms the same signal with the same parameters, so edge35 computes that STFT once.
EdgeRhythm edge_rhythm(const Audio& slice, PitchTracker* pitches) {
  EdgeRhythm r;
  r.y = load_at(slice, kEdgeRate);
  const Matrix bank = mel_filterbank(kEdgeRate, kMelFftSize, kMelBands);
  MelProjector mel(bank, centred_frame_count(r.y.size(), kHop));
  for_each_stft_frame(r.y, kMelFftSize, kHop, StftWindow::kHann, [&](size_t t, const Complex64* frame) {
    mel.add(t, frame);
    if (pitches) pitches->add(frame);
  });
  r.log_mel = power_to_db(mel.take(), DbReference::kUnit);
  r.env = onset_strength(r.log_mel, BandAggregate::kMean);
  return r;
}

}  // namespace

FeatureSet parse_feature_set(const std::string& name) {
  if (name == "edge35") return FeatureSet::kEdge35;
  if (name == "bailando438") return FeatureSet::kBailando438;
  throw Error("unknown feature set '" + name + "' (expected edge35 or bailando438)");
}

size_t feature_dims(FeatureSet set) { return set == FeatureSet::kEdge35 ? kEdgeDims : kBailandoDims; }

std::optional<double> aist_start_bpm(const std::string& file_stem) {
  std::vector<std::string> fields;
  size_t begin = 0;
  for (;;) {
    const size_t end = file_stem.find('_', begin);
    fields.push_back(file_stem.substr(begin, end - begin));
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  if (fields.size() < 5 || fields[4].size() != 4 || fields[4][3] < '0' || fields[4][3] > '9') return std::nullopt;
  const std::string genre = fields[4].substr(0, 3);
  const int digit = fields[4][3] - '0';
  static const std::vector<std::string> kTensOfBpm = {"mBR", "mPO", "mLO", "mMH", "mLH", "mWA", "mKR", "mJS", "mJB"};
  if (std::find(kTensOfBpm.begin(), kTensOfBpm.end(), genre) != kTensOfBpm.end()) return 80.0 + 10.0 * digit;
  if (genre == "mHO") return 110.0 + 5.0 * digit;
  return std::nullopt;
}

double fallback_start_bpm(const Audio& slice) {
  const std::vector<float> y = load_at(slice, kTempoFallbackRate);
  const std::vector<double> env =
      onset_strength(log_mel_spectrogram(y, kTempoFallbackRate, DbReference::kUnit), BandAggregate::kMean);
  return estimate_tempo(env, kTempoFallbackRate, kHop, kDefaultStartBpm);
}

BeatTrack edge_beats(const Audio& slice, std::optional<double> start_bpm) {
  const EdgeRhythm r = edge_rhythm(slice, nullptr);
  return track_beats(r.env, kEdgeRate, kHop, start_bpm ? *start_bpm : fallback_start_bpm(slice));
}

Matrix edge35_features(const Audio& slice, std::optional<double> start_bpm) {
  // The fallback first: its 22050-Hz buffers are freed before the 15360-Hz ones exist, which
  // keeps the peak memory (and the first call's page faults) lower.
  const double bpm = start_bpm ? *start_bpm : fallback_start_bpm(slice);
  PitchTracker pitches(kEdgeRate);
  const EdgeRhythm r = edge_rhythm(slice, &pitches);
  const size_t frames = r.env.size();
  const Matrix cepstra = mfcc(r.log_mel, kMfccCount);
  const Matrix cens = chroma_cens(r.y, kEdgeRate, pitches.tuning(kCqtBinsPerOctave));
  const std::vector<size_t> peaks = onset_detect(r.env, kEdgeRate, kHop);
  const BeatTrack beats = track_beats(r.env, kEdgeRate, kHop, bpm);

  Matrix out(frames, kEdgeDims);
  put_column(out, 0, r.env);
  put_rows_as_columns(out, 1, cepstra);
  put_rows_as_columns(out, 1 + kMfccCount, cens);
  put_column(out, 1 + kMfccCount + kChromaCount, one_hot(peaks, frames));
  put_column(out, 2 + kMfccCount + kChromaCount, one_hot(beats.beats, frames));
  return out;
}

Matrix bailando438_features(const Audio& slice) {
  const std::vector<float> y = load_at(slice, kBailandoRate);
  const Matrix cepstra = mfcc(log_mel_spectrogram(y, kBailandoRate, DbReference::kMaximum), kMfccCount);
  const Matrix cepstra_delta = delta_width3(cepstra);
  const HarmonicPercussive parts = hpss(y);
  const Matrix chroma = chroma_cqt(parts.harmonic, kBailandoRate);
  const std::vector<double> env =
      onset_strength(log_mel_spectrogram(parts.percussive, kBailandoRate, DbReference::kUnit), BandAggregate::kMedian);
  const BeatTrack beats = track_beats(env, kBailandoRate, kHop, kDefaultStartBpm);
  const Matrix tg = tempogram(env, kBailandoTempogramLags);

  const size_t frames = env.size();
  Matrix out(frames, kBailandoDims);
  put_rows_as_columns(out, 0, cepstra);
  put_rows_as_columns(out, kMfccCount, cepstra_delta);
  put_rows_as_columns(out, 2 * kMfccCount, chroma);
  put_column(out, 2 * kMfccCount + kChromaCount, env);
  put_column(out, 2 * kMfccCount + kChromaCount + 1, one_hot(beats.beats, frames));
  put_rows_as_columns(out, 2 * kMfccCount + kChromaCount + 2, tg);
  return out;
}

Matrix slice_features(const Audio& slice, FeatureSet set, std::optional<double> start_bpm) {
  if (set == FeatureSet::kBailando438) return bailando438_features(slice);
  Matrix all = edge35_features(slice, start_bpm);
  if (all.rows <= kEdgeSliceFrames) return all;
  Matrix kept(kEdgeSliceFrames, all.cols);
  std::copy(all.data.begin(), all.data.begin() + static_cast<std::ptrdiff_t>(kept.data.size()), kept.data.begin());
  return kept;
}

namespace {

std::string file_stem(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  return name.substr(0, name.find_last_of('.'));
}

// Decodes `path` as one slice and runs `compute` on it; errors from the computation (e.g. a file
// too short to resample) are re-thrown naming the file.
template <typename Compute>
auto with_whole_file(const std::string& path, Compute compute) {
  const Audio slice = whole_file_slice(decode_file(path));
  if (static_cast<double>(slice.samples.size()) < kMinWholeFileSeconds * slice.sample_rate) {
    fail_file(path, "too short (" + std::to_string(slice.samples.size()) + " samples; at least 0.1 s needed)");
  }
  try {
    return compute(slice);
  } catch (const Error& e) {
    fail_file(path, e.what());
  }
}

void check_finite(const Matrix& m, const std::string& path) {
  for (double v : m.data) {
    if (!std::isfinite(v)) fail_file(path, "features came out non-finite");
  }
}

}  // namespace

Matrix file_features(const std::string& path, FeatureSet set) {
  Matrix features = with_whole_file(path, [&](const Audio& slice) {
    const double seconds = static_cast<double>(slice.samples.size()) / slice.sample_rate;
    if (set == FeatureSet::kBailando438 && seconds > kMaxBailandoWholeFileSeconds) {
      throw Error("longer than " + std::to_string(int(kMaxBailandoWholeFileSeconds / 60)) +
                  " minutes; bailando438 whole-file mode would hold too large a spectrogram (cut the file)");
    }
    return set == FeatureSet::kEdge35 ? edge35_features(slice, aist_start_bpm(file_stem(path)))
                                      : bailando438_features(slice);
  });
  check_finite(features, path);
  return features;
}

BeatTrack file_beats(const std::string& path) {
  return with_whole_file(path, [&](const Audio& slice) { return edge_beats(slice, aist_start_bpm(file_stem(path))); });
}

Matrix pack_pairs(const Matrix& features) {
  Matrix packed(features.rows / 2, 2 * features.cols);
  for (size_t k = 0; k < packed.rows; ++k) {
    std::copy(features.row(2 * k), features.row(2 * k) + features.cols, packed.row(k));
    std::copy(features.row(2 * k + 1), features.row(2 * k + 1) + features.cols, packed.row(k) + features.cols);
  }
  return packed;
}

}  // namespace troupe::audio
