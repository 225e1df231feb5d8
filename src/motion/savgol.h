#pragma once
// Savitzky-Golay smoothing, equal to scipy.signal.savgol_filter(x, window_length, polyorder,
// axis=dim) with its defaults (deriv 0, mode 'interp'): interior samples are the centre value
// of a least-squares polynomial over the window around them; the first and last
// window_length/2 samples are read off the polynomial fitted to the first/last full window.
// The DBN smooths its trajectories with it.
#include <torch/torch.h>

namespace troupe::motion {

// window_length must be odd, polyorder < window_length, and x.size(dim) >= window_length.
torch::Tensor savgol_filter(const torch::Tensor& x, int64_t window_length, int64_t polyorder, int64_t dim = -1);

}  // namespace troupe::motion
