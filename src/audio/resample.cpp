#include "audio/resample.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <mutex>
#include <numeric>

#include "core/error.h"
#include "core/vector_clones.h"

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

// The table costs ~36 ms to build for kaiser_best; every call after the first reuses it.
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
      : scale_(std::min(1.0, ratio)),
        table_size_(int64_t{1} << filter.precision_bits),
        window_(cached_half_window(filter)) {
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
  // Table entries as the kernel uses them (downsampling lowers the gain by the ratio, as it
  // widens the kernel) and their forward difference, 0 past the end; computed only for the
  // entries a kernel reads.
  double value(size_t at) const { return window_[at] * scale_; }
  double delta(size_t at) const { return at + 1 < window_.size() ? value(at + 1) - value(at) : 0.0; }

  std::vector<double> wing(double frac) const {
    const double index = frac * static_cast<double>(table_size_);
    const auto offset = static_cast<int64_t>(index);
    const double eta = index - static_cast<double>(offset);
    const int64_t count = (static_cast<int64_t>(window_.size()) - offset) / step_;
    std::vector<double> w;
    for (int64_t i = 0; i < count; ++i) {
      const size_t at = static_cast<size_t>(offset + i * step_);
      w.push_back(value(at) + eta * delta(at));
    }
    return w;
  }

  double scale_;  // min(1, ratio)
  int64_t table_size_;
  int64_t step_ = 1;
  const std::vector<double>& window_;  // the cached table
};

// Sums are kept in double. resampy adds each term into its float32 output, so its results carry
// float32 rounding noise (a few ulp, |Δ| < 1.1e-6 on the golden set); that noise is not
// reproducible without its exact instruction sequence, and the exact sum is the better value.
// kDotLanes partial sums let the compiler vectorise; the function is cloned for AVX2+FMA and
// AVX-512 where the CPU has them (the fused multiply-add changes a sum's last bits, ~1e-16
// relative).
TROUPE_VECTOR_CLONES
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
// that overhang an end take the bounds-checked path. For outputs off the cached phases.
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

// The kernels of one period's phases in one table of a common width (zero-padded), so that
// the outputs of a phase in consecutive periods can share each load of its taps.
struct PhaseBank {
  size_t width = 0;                 // taps per phase, a multiple of kDotLanes
  std::vector<double> taps;         // phase j's kernel at [j·width, (j+1)·width)
  std::vector<int64_t> n;           // resampy's n of phase j's output in the first period
  std::vector<int64_t> first_tap;   // the input index that phase j's first tap meets there
  int64_t earliest_tap = 0, latest_tap = 0;  // extremes of first_tap
};

PhaseBank phase_bank(const KernelBuilder& builder, double time_increment, int64_t phases) {
  std::vector<OutputKernel> kernels;
  PhaseBank bank;
  for (int64_t j = 0; j < phases; ++j) {
    const double time = static_cast<double>(j) * time_increment;
    const auto n = static_cast<int64_t>(time);
    kernels.push_back(builder.build(time - static_cast<double>(n)));
    bank.n.push_back(n);
    bank.first_tap.push_back(n + kernels.back().first_offset);
    bank.width = std::max(bank.width, kernels.back().taps.size());
  }
  bank.taps.assign(kernels.size() * bank.width, 0.0);
  for (size_t j = 0; j < kernels.size(); ++j) {
    std::copy(kernels[j].taps.begin(), kernels[j].taps.end(), bank.taps.begin() + static_cast<std::ptrdiff_t>(j * bank.width));
  }
  bank.earliest_tap = *std::min_element(bank.first_tap.begin(), bank.first_tap.end());
  bank.latest_tap = *std::max_element(bank.first_tap.begin(), bank.first_tap.end());
  return bank;
}

// x[begin, end) in double, zero outside the input: the kernels that overhang an end then need
// no bounds checks, and no tap pays a float -> double conversion.
void load_window(const std::vector<float>& x, int64_t begin, int64_t end, std::vector<double>& window) {
  window.assign(static_cast<size_t>(end - begin), 0.0);
  const int64_t from = std::max<int64_t>(begin, 0), to = std::min<int64_t>(end, static_cast<int64_t>(x.size()));
  for (int64_t i = from; i < to; ++i) window[static_cast<size_t>(i - begin)] = x[static_cast<size_t>(i)];
}

// One phase's kernel against kPeriodsPerPass windows `stride` samples apart (its outputs in
// consecutive periods): each tap load serves kPeriodsPerPass independent sums, which keeps
// the multiply-add units busy instead of waiting on one accumulator's latency (with AVX-512 this
// runs close to the FMA units' peak on the build machine). The partial sums and their order are
// dot()'s, so the results are bit-identical to it; AVX2 and AVX-512 both fuse the multiply-add,
// so their clones agree too.
constexpr size_t kPeriodsPerPass = 4;
// Unaligned (8-byte) vectors of kDotLanes doubles that may alias the double arrays they read.
typedef double DotLanes __attribute__((vector_size(kDotLanes * sizeof(double)), aligned(sizeof(double)), may_alias));
const DotLanes& lanes_at(const double* p) { return *reinterpret_cast<const DotLanes*>(p); }

// sums[p] = acc[p][0] + acc[p][1] + ... + acc[p][7], left to right as dot() adds them, for the
// four accumulators at once: the 4 × 8 partial sums are transposed in registers, so that lane b
// of all four is added in one vector operation (the compiler's scalar adds through the stack
// made resampling 5–10% slower).
static_assert(kPeriodsPerPass == 4 && kDotLanes == 8, "the transpose below is written for 4 × 8");
typedef long long LaneIndices __attribute__((vector_size(kDotLanes * sizeof(long long))));
typedef double PeriodSums __attribute__((vector_size(kPeriodsPerPass * sizeof(double))));

void add_lanes_in_order(const DotLanes (&acc)[kPeriodsPerPass], double* sums) {
  const LaneIndices low_pairs{0, 8, 1, 9, 2, 10, 3, 11}, high_pairs{4, 12, 5, 13, 6, 14, 7, 15};
  const LaneIndices low_quads{0, 1, 8, 9, 2, 3, 10, 11}, high_quads{4, 5, 12, 13, 6, 7, 14, 15};
  const DotLanes a01 = __builtin_shuffle(acc[0], acc[1], low_pairs), b01 = __builtin_shuffle(acc[0], acc[1], high_pairs);
  const DotLanes a23 = __builtin_shuffle(acc[2], acc[3], low_pairs), b23 = __builtin_shuffle(acc[2], acc[3], high_pairs);
  // by_lane[k] holds lanes 2k and 2k + 1 of the four accumulators, in period order.
  const DotLanes by_lane[4] = {__builtin_shuffle(a01, a23, low_quads), __builtin_shuffle(a01, a23, high_quads),
                               __builtin_shuffle(b01, b23, low_quads), __builtin_shuffle(b01, b23, high_quads)};
  PeriodSums total = {};
  for (const DotLanes& pair : by_lane) {
    PeriodSums lane[2];
    std::memcpy(lane, &pair, sizeof lane);
    total += lane[0];
    total += lane[1];
  }
  std::memcpy(sums, &total, sizeof total);
}

TROUPE_VECTOR_CLONES
void dot_periods(const double* taps, size_t width, const double* window, size_t stride, double* sums) {
  DotLanes acc[kPeriodsPerPass] = {};
  for (size_t i = 0; i < width; i += kDotLanes) {
    const DotLanes t = lanes_at(taps + i);
    for (size_t p = 0; p < kPeriodsPerPass; ++p) acc[p] += t * lanes_at(window + p * stride + i);
  }
  add_lanes_in_order(acc, sums);
}

// Inputs converted per block of periods: about this many (~32 KB of doubles, L1-sized; larger
// blocks measured slower).
constexpr int64_t kBlockInputs = 4096;

// Polyphase evaluation. With sr_in/sr_out = M/L in lowest terms, output t = j + q·L sits at
// input time n_j + q·M + frac_j, so the L kernels of the first period serve every output.
// Periods are taken in blocks whose input span fits in cache; within a block every phase runs
// over all its periods before the next phase's taps are loaded.
void resample_polyphase(const std::vector<float>& x, const KernelBuilder& builder, double time_increment, int64_t phases,
                        int64_t advance, std::vector<float>& y, int64_t n_out) {
  const PhaseBank bank = phase_bank(builder, time_increment, std::min(phases, n_out));
  const int64_t passes_per_block = std::max<int64_t>(1, kBlockInputs / (advance * static_cast<int64_t>(kPeriodsPerPass)));
  const int64_t block_periods = passes_per_block * static_cast<int64_t>(kPeriodsPerPass);
  const int64_t periods = (n_out + phases - 1) / phases;
  std::vector<double> window;
  for (int64_t q0 = 0; q0 < periods; q0 += block_periods) {
    const int64_t begin = bank.earliest_tap + q0 * advance;
    load_window(x, begin, bank.latest_tap + (q0 + block_periods - 1) * advance + static_cast<int64_t>(bank.width), window);
    for (size_t j = 0; j < bank.n.size(); ++j) {
      for (int64_t q = q0; q < q0 + block_periods; q += static_cast<int64_t>(kPeriodsPerPass)) {
        double sums[kPeriodsPerPass];
        dot_periods(bank.taps.data() + j * bank.width, bank.width,
                    window.data() + (bank.first_tap[j] + q * advance - begin), static_cast<size_t>(advance), sums);
        for (size_t p = 0; p < kPeriodsPerPass; ++p) {
          const int64_t t = static_cast<int64_t>(j) + (q + static_cast<int64_t>(p)) * phases;
          if (t >= n_out) break;
          // Where t·time_increment rounds across an integer, resampy's n differs from the
          // exact phase's; such an output gets its own kernel.
          const int64_t n = bank.n[j] + (q + static_cast<int64_t>(p)) * advance;
          const bool exact_phase = static_cast<int64_t>(static_cast<double>(t) * time_increment) == n;
          y[t] = exact_phase ? static_cast<float>(sums[p]) : direct_output(x, builder, time_increment, t);
        }
      }
    }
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
