#include "audio/chroma.h"

#include <cmath>
#include <limits>

#include "audio/cqt.h"
#include "audio/tuning.h"
#include "audio/window.h"

namespace troupe::audio {

namespace {

constexpr size_t kCensSmoothing = 41;

// util.normalize along the chroma axis with norm 1, 2 or ∞; columns whose norm is below the
// smallest normal float stay as they are (zero).
enum class Norm { kL1, kL2, kMax };
void normalise_columns(Matrix& m, Norm norm) {
  for (size_t t = 0; t < m.cols; ++t) {
    double length = 0.0;
    for (size_t c = 0; c < m.rows; ++c) {
      const double v = std::abs(m(c, t));
      if (norm == Norm::kL1) length += v;
      if (norm == Norm::kL2) length += v * v;
      if (norm == Norm::kMax) length = std::max(length, v);
    }
    if (norm == Norm::kL2) length = std::sqrt(length);
    if (length < std::numeric_limits<float>::min()) continue;
    for (size_t c = 0; c < m.rows; ++c) m(c, t) /= length;
  }
}

double quantise(double x) {
  return 0.25 * ((x > 0.4) + (x > 0.2) + (x > 0.1) + (x > 0.05));
}

Matrix raw_chroma(const std::vector<float>& y, double sr) {
  return fold_to_chroma(cqt_magnitude(y, sr, estimate_tuning(y, sr, kCqtBinsPerOctave)));
}

}  // namespace

Matrix fold_to_chroma(const Matrix& cqt) {
  constexpr size_t kBinsPerChroma = kCqtBinsPerOctave / kChromaCount;
  Matrix chroma(kChromaCount, cqt.cols);
  for (size_t b = 0; b < cqt.rows; ++b) {
    // Bin 0 of each octave is C; the bin just below it (35 of the octave) also belongs to C.
    const size_t c = ((b + 1) % kCqtBinsPerOctave) / kBinsPerChroma;
    for (size_t t = 0; t < cqt.cols; ++t) chroma(c, t) += cqt(b, t);
  }
  return chroma;
}

Matrix chroma_cqt(const std::vector<float>& y, double sr) {
  Matrix chroma = raw_chroma(y, sr);
  normalise_columns(chroma, Norm::kMax);
  return chroma;
}

Matrix cens_from_chroma(const Matrix& chroma) {
  Matrix quantised = chroma;
  normalise_columns(quantised, Norm::kL1);
  for (double& v : quantised.data) v = quantise(v);

  std::vector<double> window = hann_symmetric(kCensSmoothing + 2);
  double total = 0.0;
  for (double w : window) total += w;
  for (double& w : window) w /= total;
  const auto half = static_cast<int64_t>(window.size() / 2);
  const auto frames = static_cast<int64_t>(chroma.cols);
  Matrix cens(chroma.rows, chroma.cols);
  for (size_t c = 0; c < chroma.rows; ++c) {
    for (int64_t t = 0; t < frames; ++t) {
      double sum = 0.0;
      for (int64_t k = -half; k <= half; ++k) {
        if (t + k >= 0 && t + k < frames) sum += window[static_cast<size_t>(k + half)] * quantised(c, t + k);
      }
      cens(c, t) = sum;
    }
  }
  normalise_columns(cens, Norm::kL2);
  return cens;
}

Matrix chroma_cens(const std::vector<float>& y, double sr) {
  return chroma_cens(y, sr, estimate_tuning(y, sr, kCqtBinsPerOctave));
}

Matrix chroma_cens(const std::vector<float>& y, double sr, double tuning) {
  return cens_from_chroma(fold_to_chroma(cqt_magnitude(y, sr, tuning)));
}

}  // namespace troupe::audio
