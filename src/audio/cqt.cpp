#include "audio/cqt.h"

#include <algorithm>
#include <cmath>
#include <complex>

#include "audio/fft.h"
#include "audio/resample.h"
#include "audio/stft.h"
#include "audio/window.h"
#include "core/error.h"

namespace troupe::audio {

namespace {

constexpr double kC1 = 32.70319566257483;  // 440 · 2^((24 - 69) / 12)
constexpr size_t kHopLength = 512;
constexpr double kSparsity = 0.01;
constexpr double kHannBandwidth = 1.50018310546875;  // librosa's equivalent noise bandwidth of Hann


// The filters' relative bandwidth: neighbouring bins overlap at half their width.
double bandwidth_alpha() {
  const double r2 = std::pow(2.0, 2.0 / kCqtBinsPerOctave);
  return (r2 - 1.0) / (r2 + 1.0);
}

double filter_length(double q, double sr, double hz) { return q * sr / hz; }

// One row of the FFT-domain filter bank: the non-zero bins kept by sparsification.
struct SparseFilter {
  std::vector<size_t> bins;
  std::vector<Complex64> weights;
};

struct OctaveBasis {
  size_t n_fft = 0;
  std::vector<SparseFilter> filters;  // ascending frequency
};

// A Hann-windowed complex exponential of length floor(l/2) - floor(-l/2), L1-normalised.
std::vector<Complex> time_domain_filter(double hz, double sr, double length) {
  const auto begin = static_cast<int64_t>(std::floor(-length / 2.0));
  const auto end = static_cast<int64_t>(std::floor(length / 2.0));
  const std::vector<double> window = hann_periodic(static_cast<size_t>(end - begin));
  std::vector<Complex> sig;
  double l1 = 0.0;
  for (int64_t n = begin; n < end; ++n) {
    const double phase = static_cast<double>(n) * 2.0 * M_PI * hz / sr;
    sig.push_back(std::polar(window[static_cast<size_t>(n - begin)], phase));
    l1 += std::abs(sig.back());
  }
  for (Complex& v : sig) v /= l1;
  return sig;
}

// util.sparsify_rows: drop the smallest magnitudes whose cumulative share of the row's L1 mass
// stays below kSparsity.
SparseFilter sparsify(const std::vector<Complex>& row) {
  std::vector<double> mags(row.size());
  double total = 0.0;
  for (size_t k = 0; k < row.size(); ++k) total += mags[k] = std::abs(row[k]);
  std::vector<double> sorted = mags;
  std::sort(sorted.begin(), sorted.end());
  double cumulative = 0.0;
  size_t j = 0;
  for (; j < sorted.size(); ++j) {
    cumulative += sorted[j] / total;
    if (!(cumulative < kSparsity)) break;
  }
  const double keep_from = sorted[std::min(j, sorted.size() - 1)];
  SparseFilter f;
  for (size_t k = 0; k < row.size(); ++k) {
    if (mags[k] >= keep_from) {
      f.bins.push_back(k);
      f.weights.emplace_back(static_cast<float>(row[k].real()), static_cast<float>(row[k].imag()));
    }
  }
  return f;
}

// __vqt_filter_fft for one octave at rate sr, times sqrt(2^octave) to undo the decimation loss.
OctaveBasis octave_basis(const std::vector<double>& hz, double sr, double q, double gain) {
  double max_length = 0.0;
  for (double f : hz) max_length = std::max(max_length, filter_length(q, sr, f));
  OctaveBasis basis;
  basis.n_fft = static_cast<size_t>(std::pow(2.0, std::ceil(std::log2(max_length))));
  ComplexFft fft(basis.n_fft);
  for (double f : hz) {
    const double length = filter_length(q, sr, f);
    const std::vector<Complex> sig = time_domain_filter(f, sr, length);
    Complex* buffer = fft.buffer();
    std::fill(buffer, buffer + basis.n_fft, Complex(0.0, 0.0));
    const size_t left = (basis.n_fft - sig.size()) / 2;  // pad_center
    // librosa stores the padded filters as complex64 and rescales them in complex64.
    const auto scale = static_cast<float>(length / static_cast<double>(basis.n_fft));
    for (size_t i = 0; i < sig.size(); ++i) {
      const Complex64 v = Complex64(static_cast<float>(sig[i].real()), static_cast<float>(sig[i].imag())) * scale;
      buffer[left + i] = Complex(v.real(), v.imag());
    }
    fft.forward();
    SparseFilter sparse = sparsify(std::vector<Complex>(buffer, buffer + basis.n_fft / 2 + 1));
    for (Complex64& w : sparse.weights) w *= static_cast<float>(gain);
    basis.filters.push_back(std::move(sparse));
  }
  return basis;
}

// Σ weights[i]·column[bins[i]] in complex64, each product written out as GCC expands a complex
// multiply, (ac - bd) + (ad + bc)i, minus its NaN fallback (a finite spectrum never needs it).
Complex64 sparse_dot(const SparseFilter& f, const Complex64* column) {
  float re = 0.0f, im = 0.0f;
  for (size_t i = 0; i < f.bins.size(); ++i) {
    const Complex64 w = f.weights[i], c = column[f.bins[i]];
    re += w.real() * c.real() - w.imag() * c.imag();
    im += w.real() * c.imag() + w.imag() * c.real();
  }
  return {re, im};
}

// Filter responses of one octave: bins × frames, from a rectangular-window STFT.
std::vector<std::vector<Complex64>> octave_response(const std::vector<float>& y, const OctaveBasis& basis, size_t hop) {
  std::vector<std::vector<Complex64>> response(basis.filters.size(),
                                               std::vector<Complex64>(centred_frame_count(y.size(), hop)));
  for_each_stft_frame(y, basis.n_fft, hop, StftWindow::kRectangular, [&](size_t t, const Complex64* column) {
    for (size_t b = 0; b < basis.filters.size(); ++b) {
      const SparseFilter& f = basis.filters[b];
      response[b][t] = sparse_dot(f, column);
    }
  });
  return response;
}

// librosa.resample(y, 2, 1, res_type="kaiser_fast", scale=True).
std::vector<float> halve(const std::vector<float>& y) {
  std::vector<float> half = resample(y, 2, 1, kKaiserFast);
  const double gain = 1.0 / std::sqrt(0.5);
  for (float& v : half) v = static_cast<float>(v * gain);
  return half;
}

void check_supported_rate(double sr, double top_hz, double q) {
  const double cutoff = top_hz * (1.0 + 0.5 * kHannBandwidth / q);
  const double nyquist = sr / 2.0;
  const double fast_band = kKaiserFast.rolloff * nyquist;
  const bool uses_kaiser_fast = cutoff < fast_band;
  const bool no_early_downsampling = std::ceil(std::log2(fast_band / cutoff)) - 1.0 - 1.0 <= 0.0;
  if (!uses_kaiser_fast || !no_early_downsampling) {
    throw Error("CQT at " + std::to_string(sr) + " Hz is not supported (only rates needing no early downsampling)");
  }
}

}  // namespace

Matrix cqt_magnitude(const std::vector<float>& y, double sr, double tuning) {
  const size_t n_bins = kCqtBinsPerOctave * kCqtOctaves;
  const double fmin = kC1 * std::pow(2.0, tuning / kCqtBinsPerOctave);
  std::vector<double> hz(n_bins);
  for (size_t k = 0; k < n_bins; ++k) hz[k] = fmin * std::pow(2.0, static_cast<double>(k) / kCqtBinsPerOctave);
  const double q = 1.0 / bandwidth_alpha();
  check_supported_rate(sr, hz.back(), q);

  // Each halving rounds the length up and halves the hop, so no octave has fewer frames than
  // the top one, the count librosa trims the octaves to.
  Matrix magnitude(n_bins, centred_frame_count(y.size(), kHopLength));
  std::vector<float> halved;
  const std::vector<float>* signal = &y;
  for (int o = 0; o < kCqtOctaves; ++o) {  // top octave first
    if (o > 0) {
      halved = halve(*signal);
      signal = &halved;
    }
    const double gain = std::sqrt(std::pow(2.0, o));
    const double octave_sr = sr / std::pow(2.0, o);
    const size_t first_bin = n_bins - (o + 1) * kCqtBinsPerOctave;
    const std::vector<double> octave_hz(hz.begin() + first_bin, hz.begin() + first_bin + kCqtBinsPerOctave);
    const std::vector<std::vector<Complex64>> response =
        octave_response(*signal, octave_basis(octave_hz, octave_sr, q, gain), kHopLength >> o);
    for (int b = 0; b < kCqtBinsPerOctave; ++b) {
      // Undo the L1 normalisation's dependence on filter length, as librosa's scale=True does.
      const auto norm = static_cast<float>(std::sqrt(filter_length(q, sr, octave_hz[b])));
      double* row = magnitude.row(first_bin + b);
      for (size_t t = 0; t < magnitude.cols; ++t) row[t] = complex64_abs(response[b][t] / norm);
    }
  }
  return magnitude;
}

}  // namespace troupe::audio
