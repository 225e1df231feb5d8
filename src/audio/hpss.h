#pragma once
// Harmonic/percussive source separation as librosa 0.9.2's effects.hpss(y): median filters
// of |STFT| (2048/512, Hann) over 31 frames (harmonic) and 31 bins (percussive), both with
// scipy's "reflect" edges; soft masks with power 2 (0.5 each where both medians vanish); each
// part resynthesised by istft to len(y) samples.
#include <cstddef>
#include <vector>

namespace troupe::audio {

struct HarmonicPercussive {
  std::vector<float> harmonic;
  std::vector<float> percussive;
};

HarmonicPercussive hpss(const std::vector<float>& y);

// scipy.ndimage.median_filter(x, size, mode="reflect") on a contiguous 1-D sequence of n
// values; size odd. Exposed for its own test.
void median_filter_reflect(const float* in, float* out, size_t n, size_t size);

}  // namespace troupe::audio
