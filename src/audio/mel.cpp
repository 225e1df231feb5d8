#include "audio/mel.h"

#include <algorithm>
#include <cmath>

namespace troupe::audio {

namespace {
// Slaney's scale: linear (200/3 Hz per mel) below 1 kHz, logarithmic above.
constexpr double kHzPerMel = 200.0 / 3.0;
constexpr double kLogStartHz = 1000.0;
constexpr double kLogStartMel = kLogStartHz / kHzPerMel;
const double kLogStep = std::log(6.4) / 27.0;

// librosa compares against amin after the spectrogram has become float32, so the floor is
// float32(1e-10); it shows in the silence MFCC.
constexpr double kAmin = static_cast<double>(1e-10f);
constexpr double kTopDb = 80.0;
}  // namespace

double hz_to_mel_slaney(double hz) {
  return hz >= kLogStartHz ? kLogStartMel + std::log(hz / kLogStartHz) / kLogStep : hz / kHzPerMel;
}

double mel_to_hz_slaney(double mel) {
  return mel >= kLogStartMel ? kLogStartHz * std::exp(kLogStep * (mel - kLogStartMel)) : kHzPerMel * mel;
}

Matrix mel_filterbank(double sr, size_t n_fft, size_t n_mels) {
  const size_t bins = n_fft / 2 + 1;
  // n_mels + 2 edges equally spaced in mel from 0 Hz to Nyquist.
  std::vector<double> edges(n_mels + 2);
  const double top = hz_to_mel_slaney(sr / 2.0);
  for (size_t i = 0; i < edges.size(); ++i) {
    edges[i] = mel_to_hz_slaney(top * static_cast<double>(i) / static_cast<double>(n_mels + 1));
  }
  Matrix bank(n_mels, bins);
  for (size_t m = 0; m < n_mels; ++m) {
    const double lower_width = edges[m + 1] - edges[m], upper_width = edges[m + 2] - edges[m + 1];
    const double area_norm = 2.0 / (edges[m + 2] - edges[m]);
    for (size_t k = 0; k < bins; ++k) {
      const double f = sr * static_cast<double>(k) / static_cast<double>(n_fft);
      const double rising = (f - edges[m]) / lower_width, falling = (edges[m + 2] - f) / upper_width;
      bank(m, k) = std::max(0.0, std::min(rising, falling)) * area_norm;
    }
  }
  return bank;
}

Matrix mel_power(const std::vector<float>& y, const Matrix& bank) {
  // Each triangle covers a few bins; summing only those keeps this at ~2 MAC per bin.
  std::vector<size_t> first(bank.rows, 0), last(bank.rows, 0);
  for (size_t m = 0; m < bank.rows; ++m) {
    const double* weights = bank.row(m);
    while (first[m] < bank.cols && weights[first[m]] == 0.0) ++first[m];
    last[m] = bank.cols;
    while (last[m] > first[m] && weights[last[m] - 1] == 0.0) --last[m];
  }
  Matrix mel(bank.rows, centred_frame_count(y.size(), kHop));
  std::vector<double> power(bank.cols);
  for_each_stft_frame(y, kMelFftSize, kHop, StftWindow::kHann, [&](size_t t, const Complex64* frame) {
    for (size_t k = 0; k < bank.cols; ++k) power[k] = std::norm(std::complex<double>(frame[k]));
    for (size_t m = 0; m < bank.rows; ++m) {
      const double* weights = bank.row(m);
      double sum = 0.0;
      for (size_t k = first[m]; k < last[m]; ++k) sum += weights[k] * power[k];
      mel(m, t) = sum;
    }
  });
  return mel;
}

Matrix power_to_db(const Matrix& power, DbReference reference) {
  double ref = 1.0;
  if (reference == DbReference::kMaximum) ref = *std::max_element(power.data.begin(), power.data.end());
  const double ref_db = 10.0 * std::log10(std::max(kAmin, ref));
  Matrix db(power.rows, power.cols);
  for (size_t i = 0; i < power.data.size(); ++i) db.data[i] = 10.0 * std::log10(std::max(kAmin, power.data[i])) - ref_db;
  const double floor = *std::max_element(db.data.begin(), db.data.end()) - kTopDb;
  for (double& v : db.data) v = std::max(v, floor);
  return db;
}

Matrix log_mel_spectrogram(const std::vector<float>& y, double sr, DbReference reference) {
  return power_to_db(mel_power(y, mel_filterbank(sr, kMelFftSize, kMelBands)), reference);
}

}  // namespace troupe::audio
