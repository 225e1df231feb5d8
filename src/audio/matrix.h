#pragma once
// A dense row-major matrix of doubles. Spectrogram-like results use librosa's orientation:
// rows are features (bins, bands, coefficients), columns are frames.
#include <cstddef>
#include <vector>

namespace troupe::audio {

struct Matrix {
  size_t rows = 0;
  size_t cols = 0;
  std::vector<double> data;

  Matrix() = default;
  Matrix(size_t r, size_t c, double value = 0.0) : rows(r), cols(c), data(r * c, value) {}

  double& operator()(size_t r, size_t c) { return data[r * cols + c]; }
  double operator()(size_t r, size_t c) const { return data[r * cols + c]; }
  double* row(size_t r) { return data.data() + r * cols; }
  const double* row(size_t r) const { return data.data() + r * cols; }
};

}  // namespace troupe::audio
