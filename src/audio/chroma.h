#pragma once
// Chroma from the CQT (librosa 0.9.2 chroma_cqt / chroma_cens with their defaults). Chroma c
// (C = 0 ... B = 11) sums the three CQT bins centred on pitch class c in every octave.
#include <vector>

#include "audio/matrix.h"

namespace troupe::audio {

constexpr size_t kChromaCount = 12;

// filters.cq_to_chroma applied to a 252-bin CQT magnitude: raw sums, 12 × frames.
Matrix fold_to_chroma(const Matrix& cqt);

// chroma_cqt(y, sr): tuning estimated on y, each frame divided by its maximum.
Matrix chroma_cqt(const std::vector<float>& y, double sr);

// chroma_cens from the raw chroma sums: per-frame L1 normalisation, quantisation to
// {0, .25, .5, .75, 1} at 0.05/0.1/0.2/0.4, smoothing along time by a 43-tap symmetric Hann
// (sum 1, zeros beyond the ends), per-frame L2 normalisation.
Matrix cens_from_chroma(const Matrix& chroma);

// chroma_cens(y, sr): tuning estimated on y, then the steps above.
Matrix chroma_cens(const std::vector<float>& y, double sr);
// The same with y's tuning (estimate_tuning(y, sr, kCqtBinsPerOctave)) already known.
Matrix chroma_cens(const std::vector<float>& y, double sr, double tuning);

}  // namespace troupe::audio
