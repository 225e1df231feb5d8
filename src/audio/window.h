#pragma once
// Hann windows as scipy.signal.get_window builds them: "periodic" (fftbins=True, the STFT
// default) divides by n, "symmetric" (fftbins=False) by n - 1.
#include <cstddef>
#include <vector>

namespace troupe::audio {

std::vector<double> hann_periodic(size_t n);
std::vector<double> hann_symmetric(size_t n);

}  // namespace troupe::audio
