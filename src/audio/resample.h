#pragma once
// Band-limited resampling equal to resampy 0.4.2, the resampler behind librosa 0.9.2's load()
// ("kaiser_best") and its CQT octave decimation ("kaiser_fast"). Packaged resamplers (soxr,
// libsamplerate) differ from it by 28-30 dB SNR, which moves MFCCs by several units, so the
// algorithm is reproduced here, filter table included.
#include <vector>

namespace troupe::audio {

// A Kaiser-windowed sinc, tabulated at 2^precision_bits points per zero crossing. The values
// are those from which resampy's shipped .npz tables were generated (they rebuild to 2e-12).
struct KaiserFilter {
  int zero_crossings;
  int precision_bits;
  double rolloff;  // cut-off as a fraction of the Nyquist rate
  double beta;     // Kaiser window shape
};
inline constexpr KaiserFilter kKaiserBest{50, 13, 0.9173473712608761, 12.984585250325};
inline constexpr KaiserFilter kKaiserFast{24, 9, 0.8682120388377784, 9.903224488865};

// The right wing of the interpolation filter, h[i] for i = 0 ... zero_crossings·2^bits:
// rolloff·sinc(rolloff·i/2^bits) times the right half of a Kaiser window of 2·Z·2^bits + 1 taps.
std::vector<double> kaiser_half_window(const KaiserFilter& filter);

// librosa.resample(x, sr_in, sr_out, res_type=...) without scaling: resampy's floor(N·r)
// outputs, zero-padded to ceil(N·r) as librosa's fix_length does. Throws troupe::Error if the
// input is too short to yield a single output sample.
std::vector<float> resample(const std::vector<float>& x, int sr_in, int sr_out, const KaiserFilter& filter);

}  // namespace troupe::audio
