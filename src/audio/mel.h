#pragma once
// The log-mel spectrogram shared by the onset envelope and the MFCCs (librosa 0.9.2):
// |STFT|² with n_fft 2048, hop 512, periodic Hann; 128 Slaney-scale, Slaney-normalised mel
// bands from 0 Hz to sr/2; power_to_db with amin 1e-10 and an 80-dB floor below the maximum
// of the whole matrix (so the floor is per slice).
#include <cstddef>
#include <utility>
#include <vector>

#include "audio/matrix.h"
#include "audio/stft.h"

namespace troupe::audio {

constexpr size_t kMelFftSize = 2048;
constexpr size_t kHop = 512;
constexpr size_t kMelBands = 128;

double hz_to_mel_slaney(double hz);
double mel_to_hz_slaney(double mel);

// Triangular filters, bands × (n_fft/2 + 1), each scaled to unit area (norm "slaney").
Matrix mel_filterbank(double sr, size_t n_fft, size_t n_mels);

// |STFT|² (2048/512, Hann) of y projected onto the bank: bands × frames.
Matrix mel_power(const std::vector<float>& y, const Matrix& bank);

// mel_power frame by frame: add(t, frame) takes frame t of that STFT, take() returns the
// bands × frames result. For callers that feed the same STFT to something else too.
class MelProjector {
 public:
  MelProjector(const Matrix& bank, size_t frames);
  void add(size_t t, const Complex64* frame);
  Matrix take() { return std::move(mel_); }

 private:
  const Matrix& bank_;
  std::vector<size_t> first_, last_;  // each band's non-zero bins
  std::vector<double> power_;         // per-frame scratch
  Matrix mel_;
};

enum class DbReference {
  kUnit,     // ref = 1.0 (librosa's default; EDGE, onset envelopes)
  kMaximum,  // ref = np.max (Bailando's MFCC)
};
// power_to_db(S, ref, amin=1e-10, top_db=80), in place on the (moved-in) power matrix.
Matrix power_to_db(Matrix power, DbReference reference);

// The whole chain above for a signal at rate sr.
Matrix log_mel_spectrogram(const std::vector<float>& y, double sr, DbReference reference);

}  // namespace troupe::audio
