#include "motion/savgol.h"

#include <string>

#include "core/error.h"

namespace troupe::motion {
using torch::indexing::Slice;

namespace {

// The (window x window) least-squares projection onto polynomials of degree <= polyorder,
// in float64: row i maps a window of samples to the fitted polynomial's value at position i.
// (Centred abscissae keep the Vandermonde matrix well conditioned; the projection is the same.)
torch::Tensor polynomial_projection(int64_t window_length, int64_t polyorder) {
  const auto positions = torch::arange(window_length, torch::kFloat64) - static_cast<double>(window_length / 2);
  const auto powers = torch::arange(polyorder + 1, torch::kFloat64);
  const auto vandermonde = positions.unsqueeze(1).pow(powers.unsqueeze(0));  // (W, order+1)
  return torch::matmul(vandermonde, torch::linalg::pinv(vandermonde));
}

}  // namespace

torch::Tensor savgol_filter(const torch::Tensor& x, int64_t window_length, int64_t polyorder, int64_t dim) {
  if (window_length < 1 || window_length % 2 == 0)
    throw Error("savgol_filter: window_length must be a positive odd number, got " + std::to_string(window_length));
  if (polyorder >= window_length)
    throw Error("savgol_filter: polyorder (" + std::to_string(polyorder) + ") must be less than window_length (" +
                std::to_string(window_length) + ")");
  const int64_t length = x.size(dim);
  if (length < window_length)
    throw Error("savgol_filter: the signal has " + std::to_string(length) + " samples, fewer than the window (" +
                std::to_string(window_length) + ")");

  const int64_t half = window_length / 2;
  const auto projection = polynomial_projection(window_length, polyorder).to(x.options());
  const auto series = x.movedim(dim, -1).reshape({-1, length});  // (N, length)

  const auto centre_weights = projection[half].reshape({1, 1, window_length});
  const auto interior = torch::conv1d(series.unsqueeze(1), centre_weights).squeeze(1);  // (N, length - 2 half)
  const auto head = torch::matmul(series.index({Slice(), Slice(0, window_length)}),
                                  projection.index({Slice(0, half)}).t());
  const auto tail = torch::matmul(series.index({Slice(), Slice(length - window_length, length)}),
                                  projection.index({Slice(window_length - half, window_length)}).t());

  auto moved_shape = x.movedim(dim, -1).sizes().vec();
  return torch::cat({head, interior, tail}, -1).reshape(moved_shape).movedim(-1, dim);
}

}  // namespace troupe::motion
