#include "audio/beat.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "audio/tempogram.h"
#include "audio/window.h"

namespace troupe::audio {

namespace {

constexpr double kTightness = 100.0;

// Python's round(): halves go to the even neighbour (nearbyint in the default rounding mode).
int64_t round_half_even(double x) { return static_cast<int64_t>(std::nearbyint(x)); }

// scipy.signal.convolve(x, kernel, "same") for an odd-length kernel.
std::vector<double> convolve_same(const std::vector<double>& x, const std::vector<double>& kernel) {
  const auto n = static_cast<int64_t>(x.size()), m = static_cast<int64_t>(kernel.size());
  const int64_t shift = (m - 1) / 2;
  std::vector<double> out(x.size(), 0.0);
  for (int64_t t = 0; t < n; ++t) {
    double sum = 0.0;
    for (int64_t k = 0; k < m; ++k) {
      const int64_t at = t + shift - k;
      if (at >= 0 && at < n) sum += x[at] * kernel[k];
    }
    out[t] = sum;
  }
  return out;
}

double sample_std(const std::vector<double>& x) {
  if (x.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  double ss = 0.0;
  for (double v : x) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / static_cast<double>(x.size() - 1));
}

// The envelope in units of its sample standard deviation, smoothed by a Gaussian whose width
// follows the beat period.
std::vector<double> local_score(std::vector<double> env, int64_t period) {
  const double norm = sample_std(env);
  if (norm > 0) {
    for (double& v : env) v /= norm;
  }
  std::vector<double> kernel;
  for (int64_t k = -period; k <= period; ++k) {
    const double z = static_cast<double>(k) * 32.0 / static_cast<double>(period);
    kernel.push_back(std::exp(-0.5 * z * z));
  }
  return convolve_same(env, kernel);
}

struct DpResult {
  std::vector<int64_t> backlink;
  std::vector<double> cumscore;
};

DpResult dynamic_programme(const std::vector<double>& score, int64_t period) {
  // Predecessors sit 2·period to round(period/2) frames back, weighted by how far the spacing
  // is from one period on a log scale.
  const int64_t nearest = round_half_even(static_cast<double>(period) / 2.0);
  std::vector<int64_t> offsets;
  std::vector<double> weight;
  for (int64_t w = -2 * period; w <= -nearest; ++w) {
    offsets.push_back(w);
    const double l = std::log(-static_cast<double>(w) / static_cast<double>(period));
    weight.push_back(-kTightness * l * l);
  }
  const double max_score = *std::max_element(score.begin(), score.end());
  DpResult r{std::vector<int64_t>(score.size(), 0), std::vector<double>(score.size(), 0.0)};
  bool first_beat = true;
  for (size_t i = 0; i < score.size(); ++i) {
    size_t best = 0;
    double best_value = -std::numeric_limits<double>::infinity();
    for (size_t j = 0; j < offsets.size(); ++j) {
      const int64_t from = static_cast<int64_t>(i) + offsets[j];
      // librosa's quirk: a predecessor before the start contributes its weight alone.
      const double value = weight[j] + (from >= 0 ? r.cumscore[from] : 0.0);
      if (value > best_value) {
        best_value = value;
        best = j;
      }
    }
    r.cumscore[i] = score[i] + best_value;
    if (first_beat && score[i] < 0.01 * max_score) {
      r.backlink[i] = -1;
    } else {
      r.backlink[i] = static_cast<int64_t>(i) + offsets[best];
      first_beat = false;
    }
  }
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t mid = v.size() / 2;
  return v.size() % 2 ? v[mid] : 0.5 * (v[mid - 1] + v[mid]);
}

// util.localmax: strictly above the left neighbour, at least the right one (edges repeated).
std::vector<bool> local_maxima(const std::vector<double>& x) {
  std::vector<bool> is_max(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    const double left = x[i == 0 ? 0 : i - 1], right = x[i + 1 < x.size() ? i + 1 : i];
    is_max[i] = x[i] > left && x[i] >= right;
  }
  return is_max;
}

size_t last_beat(const std::vector<double>& cumscore) {
  const std::vector<bool> is_max = local_maxima(cumscore);
  std::vector<double> peak_scores;
  for (size_t i = 0; i < cumscore.size(); ++i) {
    if (is_max[i]) peak_scores.push_back(cumscore[i]);
  }
  const double med = peak_scores.empty() ? std::numeric_limits<double>::quiet_NaN() : median(peak_scores);
  size_t last = 0;
  for (size_t i = 0; i < cumscore.size(); ++i) {
    // 2·cum·[is max] > median: with a negative median, non-maxima qualify too, as in librosa.
    if (cumscore[i] * (is_max[i] ? 1.0 : 0.0) * 2.0 > med) last = i;
  }
  return last;
}

std::vector<size_t> trim_beats(const std::vector<double>& score, const std::vector<size_t>& beats) {
  std::vector<double> at_beats;
  for (size_t b : beats) at_beats.push_back(score[b]);
  const std::vector<double> smooth = convolve_same(at_beats, hann_symmetric(5));
  double mean_square = 0.0;
  for (double v : smooth) mean_square += v * v;
  const double threshold = 0.5 * std::sqrt(mean_square / static_cast<double>(smooth.size()));
  size_t first = beats.size(), last = 0;
  for (size_t i = 0; i < smooth.size(); ++i) {
    if (smooth[i] > threshold) {
      first = std::min(first, i);
      last = i;
    }
  }
  if (first == beats.size()) return {};
  return std::vector<size_t>(beats.begin() + first, beats.begin() + last);  // end exclusive: librosa's quirk
}

}  // namespace

BeatTrack track_beats(const std::vector<double>& env, double sr, size_t hop, double start_bpm) {
  BeatTrack result;
  if (std::none_of(env.begin(), env.end(), [](double v) { return v != 0.0; })) return result;
  result.tempo_bpm = estimate_tempo(env, sr, hop, start_bpm);
  const double fps = sr / static_cast<double>(hop);
  const int64_t period = round_half_even(60.0 * fps / result.tempo_bpm);
  const std::vector<double> score = local_score(env, period);
  const DpResult dp = dynamic_programme(score, period);
  std::vector<size_t> beats{last_beat(dp.cumscore)};
  while (dp.backlink[beats.back()] >= 0) beats.push_back(static_cast<size_t>(dp.backlink[beats.back()]));
  std::reverse(beats.begin(), beats.end());
  result.beats = trim_beats(score, beats);
  return result;
}

}  // namespace troupe::audio
