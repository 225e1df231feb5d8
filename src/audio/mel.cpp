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

// Each triangle covers a few bins; summing only those keeps this at ~2 MAC per bin.
MelProjector::MelProjector(const Matrix& bank, size_t frames)
    : bank_(bank), first_(bank.rows, 0), last_(bank.rows, 0), power_(bank.cols), mel_(bank.rows, frames) {
  for (size_t m = 0; m < bank.rows; ++m) {
    const double* weights = bank.row(m);
    while (first_[m] < bank.cols && weights[first_[m]] == 0.0) ++first_[m];
    last_[m] = bank.cols;
    while (last_[m] > first_[m] && weights[last_[m] - 1] == 0.0) --last_[m];
  }
}

void MelProjector::add(size_t t, const Complex64* frame) {
  for (size_t k = 0; k < bank_.cols; ++k) power_[k] = std::norm(std::complex<double>(frame[k]));
  for (size_t m = 0; m < bank_.rows; ++m) {
    const double* weights = bank_.row(m);
    double sum = 0.0;
    for (size_t k = first_[m]; k < last_[m]; ++k) sum += weights[k] * power_[k];
    mel_(m, t) = sum;
  }
}

Matrix mel_power(const std::vector<float>& y, const Matrix& bank) {
  MelProjector mel(bank, centred_frame_count(y.size(), kHop));
  for_each_stft_frame(y, kMelFftSize, kHop, StftWindow::kHann, [&](size_t t, const Complex64* frame) { mel.add(t, frame); });
  return mel.take();
}

Matrix power_to_db(Matrix power, DbReference reference) {
  double ref = 1.0;
  if (reference == DbReference::kMaximum) ref = *std::max_element(power.data.begin(), power.data.end());
  const double ref_db = 10.0 * std::log10(std::max(kAmin, ref));
  for (double& v : power.data) v = 10.0 * std::log10(std::max(kAmin, v)) - ref_db;
  const double floor = *std::max_element(power.data.begin(), power.data.end()) - kTopDb;
  for (double& v : power.data) v = std::max(v, floor);
  return power;
}

Matrix log_mel_spectrogram(const std::vector<float>& y, double sr, DbReference reference) {
  return power_to_db(mel_power(y, mel_filterbank(sr, kMelFftSize, kMelBands)), reference);
}

}  // namespace troupe::audio
