#pragma once
// Short-time Fourier transform as librosa 0.9.2 computes it: centred frames (n_fft/2 zeros of
// padding on each side, pad_mode "constant"), one-sided spectrum, frame t centred on sample
// t·hop, hence 1 + floor(N/hop) frames. And the inverse used by HPSS.
#include <cmath>
#include <complex>
#include <cstddef>
#include <functional>
#include <vector>

#include "audio/fft.h"

namespace troupe::audio {

// librosa stores STFTs as complex64 (computed in double, then rounded); so does this. Frames
// are contiguous: data[t * bins + k] is bin k of frame t.
using Complex64 = std::complex<float>;
struct Spectrum {
  size_t frames = 0;
  size_t bins = 0;
  std::vector<Complex64> data;
};

// |z| of a complex64 value as numpy's np.abs takes it: glibc's hypotf, which is the double
// sqrt(re² + im²) rounded to float (the squares are exact in double). Inline it is several
// times cheaper than the library call, and bit-identical for finite values.
inline float complex64_abs(Complex64 z) {
  const double re = z.real(), im = z.imag();
  return static_cast<float>(std::sqrt(re * re + im * im));
}

enum class StftWindow {
  kHann,         // periodic Hann, librosa's default
  kRectangular,  // "ones", used by the CQT's per-octave transforms
};

size_t centred_frame_count(size_t samples, size_t hop);

// Calls visit(t, bins) for each frame in order, bins pointing at n_fft/2 + 1 values valid only
// during the call; for consumers that reduce each frame at once and need not hold the matrix.
void for_each_stft_frame(const std::vector<float>& y, size_t n_fft, size_t hop, StftWindow window,
                         const std::function<void(size_t, const Complex64*)>& visit);

Spectrum stft(const std::vector<float>& y, size_t n_fft, size_t hop, StftWindow window);

// librosa.istft with its defaults for a Hann STFT of `frames` frames of `bins` bins: inverse FFT
// of each frame, periodic-Hann synthesis window, overlap-add, division by the window's sum of
// squares where it is not tiny, centre padding removed and the result cut or zero-padded to
// `length` samples. frame_at(t, out) writes frame t's bins, so a caller can synthesise a
// modified spectrum (e.g. masked) without materialising it.
std::vector<float> istft(size_t frames, size_t bins, const std::function<void(size_t, Complex64*)>& frame_at,
                         size_t hop, size_t length);

}  // namespace troupe::audio
