#include "audio/mfcc.h"

#include <cmath>

#include "core/error.h"

namespace troupe::audio {

Matrix mfcc(const Matrix& log_mel, size_t n_mfcc) {
  const size_t bands = log_mel.rows;
  Matrix basis(n_mfcc, bands);
  for (size_t k = 0; k < n_mfcc; ++k) {
    const double scale = std::sqrt((k == 0 ? 1.0 : 2.0) / static_cast<double>(bands));
    for (size_t n = 0; n < bands; ++n) {
      basis(k, n) = scale * std::cos(M_PI * static_cast<double>(k) * (2.0 * n + 1.0) / (2.0 * bands));
    }
  }
  Matrix out(n_mfcc, log_mel.cols);
  for (size_t k = 0; k < n_mfcc; ++k) {
    for (size_t n = 0; n < bands; ++n) {
      const double b = basis(k, n);
      const double* in = log_mel.row(n);
      double* o = out.row(k);
      for (size_t t = 0; t < log_mel.cols; ++t) o[t] += b * in[t];
    }
  }
  return out;
}

Matrix delta_width3(const Matrix& features) {
  const size_t frames = features.cols;
  if (frames < 3) throw Error("delta needs at least 3 frames");
  Matrix out(features.rows, frames);
  for (size_t r = 0; r < features.rows; ++r) {
    const double* x = features.row(r);
    double* d = out.row(r);
    for (size_t t = 1; t + 1 < frames; ++t) d[t] = 0.5 * (x[t + 1] - x[t - 1]);
    // A straight line fitted to three points has the same slope at every one of them.
    d[0] = d[1];
    d[frames - 1] = d[frames - 2];
  }
  return out;
}

}  // namespace troupe::audio
