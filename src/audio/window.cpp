#include "audio/window.h"

#include <cmath>

namespace troupe::audio {

namespace {
std::vector<double> hann_with_period(size_t n, double period) {
  std::vector<double> w(n);
  for (size_t i = 0; i < n; ++i) w[i] = 0.5 - 0.5 * std::cos(2.0 * M_PI * static_cast<double>(i) / period);
  return w;
}
}  // namespace

std::vector<double> hann_periodic(size_t n) { return n == 1 ? std::vector<double>{1.0} : hann_with_period(n, double(n)); }

std::vector<double> hann_symmetric(size_t n) {
  return n == 1 ? std::vector<double>{1.0} : hann_with_period(n, double(n - 1));
}

}  // namespace troupe::audio
