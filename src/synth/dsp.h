#pragma once
// The song synthesiser's signal pieces: a table sine, band-limited oscillators, one-pole filters,
// envelopes and decays computed by recurrence, and the mono bus voices are mixed into. Everything is
// inline: the oscillators and filters run for every sample of every voice, and inlined they compile as
// they did when the synthesiser was one file.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

namespace troupe::synth::sound {

constexpr double kTwoPi = 2.0 * M_PI;
constexpr double kMaxCutoffFraction = 0.45;  // of the sample rate, keeping every filter below Nyquist

// sin(2π·phase) for phase in [0, 1) from a table with linear interpolation (error below 1e-6):
// the oscillators and drums call it for every sample of every voice.
inline double sine(double phase) {
  constexpr size_t kTableSize = 4096;
  static const std::array<double, kTableSize + 1> kTable = [] {
    std::array<double, kTableSize + 1> table{};
    for (size_t i = 0; i <= kTableSize; ++i) table[i] = std::sin(kTwoPi * static_cast<double>(i) / kTableSize);
    return table;
  }();
  const double position = phase * kTableSize;
  const auto i = std::min(static_cast<size_t>(position), kTableSize - 1);
  const double fraction = position - static_cast<double>(i);
  return kTable[i] + fraction * (kTable[i + 1] - kTable[i]);
}

inline double midi_hz(double midi) { return 440.0 * std::pow(2.0, (midi - 69.0) / 12.0); }

// A one-pole (6 dB/octave) filter; a cut-off of 0 makes its high-pass a plain wire.
class OnePole {
 public:
  OnePole(double cutoff_hz, int rate) { set_cutoff(cutoff_hz, rate); }
  void set_cutoff(double cutoff_hz, int rate) {
    const double hz = std::min(cutoff_hz, kMaxCutoffFraction * rate);
    coefficient_ = 1.0 - std::exp(-kTwoPi * hz / rate);
  }
  double lowpass(double x) { return state_ += coefficient_ * (x - state_); }
  double highpass(double x) { return x - lowpass(x); }

 private:
  double coefficient_ = 1.0;
  double state_ = 0.0;
};

enum class Wave { kSine, kTriangle, kSaw, kSquare, kOrgan };

// The polyBLEP correction that rounds a saw's or square's jump over one sample, so that high notes
// do not fold their harmonics back into the audible band.
inline double blep(double phase, double step) {
  if (phase < step) {
    const double x = phase / step;
    return x + x - x * x - 1.0;
  }
  if (phase > 1.0 - step) {
    const double x = (phase - 1.0) / step;
    return x * x + x + x + 1.0;
  }
  return 0.0;
}

// A tonewheel organ's drawbars: harmonics 1, 2, 3, 4 and 6.
inline double organ(double phase) {
  constexpr std::array<std::pair<double, double>, 5> kDrawbars = {
      {{1.0, 1.0}, {2.0, 0.7}, {3.0, 0.45}, {4.0, 0.35}, {6.0, 0.2}}};
  double sum = 0.0, total = 0.0;
  for (const auto& [harmonic, level] : kDrawbars) {
    const double partial = harmonic * phase;
    sum += level * sine(partial - std::floor(partial));
    total += level;
  }
  return sum / total;
}

// One period of `wave` at phase in [0, 1); `step` is the phase advance per sample.
inline double oscillator(Wave wave, double phase, double step) {
  switch (wave) {
    case Wave::kSine: return sine(phase);
    case Wave::kTriangle: return 4.0 * std::abs(phase - 0.5) - 1.0;
    case Wave::kSaw: return 2.0 * phase - 1.0 - blep(phase, step);
    case Wave::kSquare: {
      const double half = std::fmod(phase + 0.5, 1.0);
      return (phase < 0.5 ? 1.0 : -1.0) + blep(phase, step) - blep(half, step);
    }
    case Wave::kOrgan: return organ(phase);
  }
  return 0.0;
}

inline double advance_phase(double phase, double step) {
  phase += step;
  return phase >= 1.0 ? phase - 1.0 : phase;
}

// Linear attack, exponential decay towards the sustain level while held, then a linear release.
struct Envelope {
  double attack_s = 0.005, decay_s = 0.3, sustain = 0.7, release_s = 0.05;
};

// An exponential decay computed by recurrence: one multiplication per sample instead of an exp().
class Decay {
 public:
  Decay(double time_constant_s, int rate) : factor_(std::exp(-1.0 / (time_constant_s * rate))) {}
  double next() {
    const double v = value_;
    value_ *= factor_;
    return v;
  }
  void restart() { value_ = 1.0; }

 private:
  double factor_;
  double value_ = 1.0;
};

// An Envelope played sample by sample for a note held `hold_s` seconds.
class EnvelopeRun {
 public:
  EnvelopeRun(const Envelope& e, double hold_s, int rate)
      : e_(e), hold_samples_(hold_s * rate), attack_samples_(e.attack_s * rate),
        release_samples_(e.release_s * rate), decay_(e.decay_s, rate) {}

  double next() {
    const double n = static_cast<double>(n_++);
    double level = n < attack_samples_ ? n / attack_samples_ : e_.sustain + (1.0 - e_.sustain) * decay_.next();
    if (n > hold_samples_) level *= std::max(0.0, 1.0 - (n - hold_samples_) / release_samples_);
    return level;
  }

 private:
  Envelope e_;
  double hold_samples_, attack_samples_, release_samples_;
  Decay decay_;
  size_t n_ = 0;
};

// A mono mix bus. Voices are added sample by sample from their start time until they end or the
// song does.
class Bus {
 public:
  Bus(size_t samples, int rate) : data_(samples, 0.0f), rate_(rate) {}
  int rate() const { return rate_; }
  std::vector<float>& data() { return data_; }

  // Adds next_sample() once per output sample for `seconds` from `start`.
  template <class NextSample>
  void add(double start, double seconds, NextSample&& next_sample) {
    const auto first = static_cast<size_t>(std::llround(start * rate_));
    const auto count = static_cast<size_t>(std::ceil(seconds * rate_));
    const size_t end = std::min(data_.size(), first + count);
    for (size_t i = first; i < end; ++i) data_[i] += static_cast<float>(next_sample());
  }

 private:
  std::vector<float> data_;
  int rate_;
};

}  // namespace troupe::synth::sound
