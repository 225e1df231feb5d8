#include "audio/resample.h"

#include <cmath>
#include <cstdint>
#include <map>
#include <mutex>
#include <numeric>

#include "core/error.h"

namespace troupe::audio {

namespace {

// Modified Bessel function of the first kind, order 0, by its power series; for the betas used
// here (< 13) the terms vanish below double precision long before 200 iterations.
double bessel_i0(double x) {
  const double q = 0.25 * x * x;
  double term = 1.0, sum = 1.0;
  for (int k = 1; k < 200 && term > sum * 1e-18; ++k) {
    term *= q / (static_cast<double>(k) * k);
    sum += term;
  }
  return sum;
}

double sinc(double x) { return x == 0.0 ? 1.0 : std::sin(M_PI * x) / (M_PI * x); }

// The table costs ~20 ms to build for kaiser_best; every call after the first reuses it.
const std::vector<double>& cached_half_window(const KaiserFilter& filter) {
  static std::mutex mutex;
  static std::map<std::pair<int, int>, std::vector<double>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto& table = cache[{filter.zero_crossings, filter.precision_bits}];
  if (table.empty()) table = kaiser_half_window(filter);
  return table;
}

// The resampy kernel for one output sample at input time n + frac, laid out in input order:
// taps[m] multiplies x[n + first_offset + m]. resampy's left wing (x[n], x[n-1], ...) and right
// wing (x[n+1], ...) both read the table at frac·2^bits + i·step, interpolating linearly. The
// taps are zero-padded to a multiple of kDotLanes for the vectorised dot product.
constexpr size_t kDotLanes = 8;
struct OutputKernel {
  int64_t first_offset = 0;
  std::vector<double> taps;
};

class KernelBuilder {
 public:
  KernelBuilder(const KaiserFilter& filter, double ratio)
      : scale_(std::min(1.0, ratio)), table_size_(int64_t{1} << filter.precision_bits) {
    const std::vector<double>& base = cached_half_window(filter);
    window_.assign(base.begin(), base.end());
    if (ratio < 1.0) {
      for (double& v : window_) v *= ratio;  // downsampling widens the kernel and lowers its gain
    }
    delta_.resize(window_.size());
    for (size_t i = 0; i + 1 < window_.size(); ++i) delta_[i] = window_[i + 1] - window_[i];
    delta_.back() = 0.0;
    step_ = static_cast<int64_t>(scale_ * static_cast<double>(table_size_));
  }

  OutputKernel build(double frac_time) const {
    const double frac = scale_ * frac_time;
    const std::vector<double> left = wing(frac), right = wing(scale_ - frac);
    OutputKernel k;
    k.first_offset = 1 - static_cast<int64_t>(left.size());
    k.taps.assign(left.rbegin(), left.rend());
    k.taps.insert(k.taps.end(), right.begin(), right.end());
    k.taps.resize((k.taps.size() + kDotLanes - 1) / kDotLanes * kDotLanes, 0.0);
    return k;
  }

 private:
  std::vector<double> wing(double frac) const {
    const double index = frac * static_cast<double>(table_size_);
    const auto offset = static_cast<int64_t>(index);
    const double eta = index - static_cast<double>(offset);
    const int64_t count = (static_cast<int64_t>(window_.size()) - offset) / step_;
    std::vector<double> w;
    for (int64_t i = 0; i < count; ++i) {
      const size_t at = static_cast<size_t>(offset + i * step_);
      w.push_back(window_[at] + eta * delta_[at]);
    }
    return w;
  }

  double scale_;
  int64_t table_size_;
  int64_t step_ = 1;
  std::vector<double> window_;
  std::vector<double> delta_;
};

// Sums are kept in double. resampy adds each term into its float32 output, so its results carry
// float32 rounding noise (a few ulp, |Δ| < 1.1e-6 on the golden set); that noise is not
// reproducible without its exact instruction sequence, and the exact sum is the better value.
// kDotLanes partial sums let the compiler vectorise; the function is cloned for AVX2+FMA where
// the CPU has it (the fused multiply-add changes a sum's last bits, ~1e-16 relative).
__attribute__((target_clones("arch=haswell", "default")))
double dot(const double* taps, const float* x, size_t n) {
  double acc[kDotLanes] = {};
  for (size_t i = 0; i < n; i += kDotLanes) {
    for (size_t b = 0; b < kDotLanes; ++b) acc[b] += taps[i + b] * static_cast<double>(x[i + b]);
  }
  double sum = 0.0;
  for (double a : acc) sum += a;
  return sum;
}

// Samples outside the input count as zero, as resampy's loop bounds make them; only kernels
// that overhang an end take the bounds-checked path.
float output_with(const OutputKernel& k, const std::vector<float>& x, int64_t n) {
  const int64_t begin = n + k.first_offset, size = static_cast<int64_t>(x.size());
  if (begin >= 0 && begin + static_cast<int64_t>(k.taps.size()) <= size) {
    return static_cast<float>(dot(k.taps.data(), x.data() + begin, k.taps.size()));
  }
  double sum = 0.0;
  for (int64_t m = std::max<int64_t>(0, -begin); m < static_cast<int64_t>(k.taps.size()) && begin + m < size; ++m) {
    sum += k.taps[m] * x[begin + m];
  }
  return static_cast<float>(sum);
}

// One output with its own kernel: resampy's n and frac for output t.
float direct_output(const std::vector<float>& x, const KernelBuilder& builder, double time_increment, int64_t t) {
  const double time = static_cast<double>(t) * time_increment;
  const auto n = static_cast<int64_t>(time);
  return output_with(builder.build(time - static_cast<double>(n)), x, n);
}

// Polyphase evaluation. With sr_in/sr_out = M/L in lowest terms, output t = j + q·L sits at
// input time n_j + q·M + frac_j, so the L kernels of the first period serve every output.
void resample_polyphase(const std::vector<float>& x, const KernelBuilder& builder, double time_increment, int64_t phases,
                        int64_t advance, std::vector<float>& y, int64_t n_out) {
  std::vector<OutputKernel> kernels;
  std::vector<int64_t> starts;
  for (int64_t j = 0; j < std::min(phases, n_out); ++j) {
    const double time = static_cast<double>(j) * time_increment;
    const auto n = static_cast<int64_t>(time);
    kernels.push_back(builder.build(time - static_cast<double>(n)));
    starts.push_back(n);
  }
  for (int64_t t = 0; t < n_out; ++t) {
    const int64_t j = t % phases, n = starts[j] + (t / phases) * advance;
    // Where t·time_increment rounds across an integer, resampy's n differs from the exact
    // phase's; such an output gets its own kernel.
    const bool exact_phase = static_cast<int64_t>(static_cast<double>(t) * time_increment) == n;
    y[t] = exact_phase ? output_with(kernels[j], x, n) : direct_output(x, builder, time_increment, t);
  }
}

// Above this many phases (unusual rates) the kernels are built per output instead of cached.
constexpr int64_t kMaxCachedPhases = 4096;

}  // namespace

std::vector<double> kaiser_half_window(const KaiserFilter& filter) {
  const int64_t per_crossing = int64_t{1} << filter.precision_bits;
  const int64_t n = per_crossing * filter.zero_crossings;
  const double norm = bessel_i0(filter.beta);
  std::vector<double> h(static_cast<size_t>(n + 1));
  for (int64_t i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / static_cast<double>(n);
    const double kaiser = bessel_i0(filter.beta * std::sqrt(std::max(0.0, 1.0 - t * t))) / norm;
    h[i] = filter.rolloff * sinc(filter.rolloff * static_cast<double>(i) / static_cast<double>(per_crossing)) * kaiser;
  }
  return h;
}

std::vector<float> resample(const std::vector<float>& x, int sr_in, int sr_out, const KaiserFilter& filter) {
  if (sr_in <= 0 || sr_out <= 0) throw Error("invalid sample rates for resampling");
  if (sr_in == sr_out) return x;
  const double ratio = static_cast<double>(sr_out) / sr_in;
  const auto n_in = static_cast<int64_t>(x.size());
  // The same double expressions as resampy (output count) and librosa (padded length).
  const auto n_out = static_cast<int64_t>(static_cast<double>(n_in) * static_cast<double>(sr_out) / sr_in);
  const auto n_padded = static_cast<int64_t>(std::ceil(static_cast<double>(n_in) * ratio));
  if (n_out < 1) throw Error("audio too short to resample from " + std::to_string(sr_in) + " Hz");

  const KernelBuilder builder(filter, ratio);
  const double time_increment = 1.0 / ratio;
  const int64_t g = std::gcd(sr_in, sr_out);
  const int64_t phases = sr_out / g, advance = sr_in / g;
  std::vector<float> y(static_cast<size_t>(n_padded), 0.0f);
  if (phases <= kMaxCachedPhases) {
    resample_polyphase(x, builder, time_increment, phases, advance, y, n_out);
  } else {
    for (int64_t t = 0; t < n_out; ++t) y[t] = direct_output(x, builder, time_increment, t);
  }
  return y;
}

}  // namespace troupe::audio
