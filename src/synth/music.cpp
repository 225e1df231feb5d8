#include "synth/music.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <string_view>

#include "core/error.h"
#include "synth/random.h"

namespace troupe::synth {

namespace {

constexpr double kTwoPi = 2.0 * M_PI;
constexpr int kStepsPerBar = 16;  // patterns are written in sixteenth notes
constexpr int kStepsPerBeat = kStepsPerBar / kBeatsPerBar;
constexpr int kMaxSongSampleRate = 192000;  // 20 minutes at this rate already need ~2 GB while rendering
constexpr double kMaxCutoffFraction = 0.45;  // of the sample rate, keeping every filter below Nyquist
constexpr size_t kFilterUpdateSamples = 16;   // a swept cut-off changes slowly enough to update in blocks
constexpr double kHitTailTimeConstants = 6.0;  // a decay is cut after 6 time constants (-52 dB)
constexpr double kHumanizeVelocity = 0.08;     // ± fraction of each drum hit's velocity
constexpr double kDuckAttackSeconds = 0.005;
constexpr double kDuckReleaseSeconds = 0.12;
constexpr double kEndFadeSeconds = 0.02;  // no click where the song is cut
constexpr double kKickClickSeconds = 0.04;
constexpr double kKickClickHighpassHz = 800.0;

// ------------------------------------------------------------------------------------------ signal pieces

// sin(2π·phase) for phase in [0, 1) from a table with linear interpolation (error below 1e-6):
// the oscillators and drums call it for every sample of every voice.
double sine(double phase) {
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

double midi_hz(double midi) { return 440.0 * std::pow(2.0, (midi - 69.0) / 12.0); }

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
double blep(double phase, double step) {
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
double organ(double phase) {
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
double oscillator(Wave wave, double phase, double step) {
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

double advance_phase(double phase, double step) {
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

// ------------------------------------------------------------------------------------------ instruments

// A pitched instrument: detuned oscillators (plus an optional sub-octave sine) through two one-pole
// low-passes whose cut-off can open at the note's start (a pluck, an envelope-filter bass).
struct Tone {
  Wave wave = Wave::kSaw;
  int unison = 1;
  double detune_cents = 0.0;  // the outer oscillators' offset; the others spread evenly between
  double sub_level = 0.0;
  double cutoff_hz = 2000.0;
  double cutoff_boost = 0.0;  // extra cut-off at the note's start, as a multiple of cutoff_hz
  double boost_decay_s = 0.1;
  Envelope envelope;
  double gain = 1.0;
};

void play_note(Bus& bus, double start, double hold_s, double midi, double velocity, const Tone& tone, Rng& rng) {
  const int rate = bus.rate();
  const double hz = midi_hz(midi);
  std::vector<double> phases(tone.unison), steps(tone.unison);
  for (int v = 0; v < tone.unison; ++v) {
    const double spread = tone.unison > 1 ? 2.0 * v / (tone.unison - 1) - 1.0 : 0.0;
    steps[v] = hz * std::pow(2.0, spread * tone.detune_cents / 1200.0) / rate;
    phases[v] = rng.unit();  // free-running oscillators: unison voices must not start in phase
  }
  double sub_phase = 0.0;
  OnePole first(tone.cutoff_hz, rate), second(tone.cutoff_hz, rate);
  EnvelopeRun envelope(tone.envelope, hold_s, rate);
  Decay boost(tone.boost_decay_s, rate);
  size_t n = 0;
  bus.add(start, hold_s + tone.envelope.release_s, [&] {
    const double boost_now = boost.next();
    if (n++ % kFilterUpdateSamples == 0 && tone.cutoff_boost > 0.0) {
      const double cutoff = tone.cutoff_hz * (1.0 + tone.cutoff_boost * boost_now);
      first.set_cutoff(cutoff, rate);
      second.set_cutoff(cutoff, rate);
    }
    double x = 0.0;
    for (int v = 0; v < tone.unison; ++v) {
      x += oscillator(tone.wave, phases[v], steps[v]);
      phases[v] = advance_phase(phases[v], steps[v]);
    }
    x = x / tone.unison + tone.sub_level * sine(sub_phase);
    sub_phase = advance_phase(sub_phase, 0.5 * hz / rate);
    return velocity * tone.gain * envelope.next() * second.lowpass(first.lowpass(x));
  });
}

// A drum: a sine whose pitch sweeps down (a kick's body, a tom, a clave) plus band-limited noise
// (snare wires, hats, a kick's click), the noise in one or more bursts (a clap's several hands).
struct Hit {
  double tone_level = 0.0, tone_hz = 0.0, tone_end_hz = 0.0, sweep_s = 0.03, tone_decay_s = 0.1;
  double noise_level = 0.0, noise_decay_s = 0.05, highpass_hz = 0.0, lowpass_hz = 20000.0;
  int bursts = 1;
  double burst_gap_s = 0.01;
  double gain = 1.0;

  double length_s() const {
    const double ring_s = std::max(tone_level > 0.0 ? tone_decay_s : 0.0, noise_level > 0.0 ? noise_decay_s : 0.0);
    return kHitTailTimeConstants * ring_s + (bursts - 1) * burst_gap_s;
  }
};

// A Hit's noise level over time: a clap's early bursts die within their gap, the last one rings
// for the full decay.
class BurstEnvelope {
 public:
  BurstEnvelope(const Hit& hit, int rate)
      : bursts_(hit.bursts), gap_samples_(static_cast<size_t>(hit.burst_gap_s * rate)),
        early_(hit.burst_gap_s / 3.0, rate), last_(hit.noise_decay_s, rate) {}

  double next() {
    const size_t burst = gap_samples_ > 0 ? n_ / gap_samples_ : 0;
    const bool starts = gap_samples_ > 0 && n_ % gap_samples_ == 0;
    ++n_;
    if (static_cast<int>(burst) >= bursts_ - 1) return last_.next();
    if (starts) early_.restart();
    return early_.next();
  }

 private:
  int bursts_;
  size_t gap_samples_;
  Decay early_, last_;
  size_t n_ = 0;
};

void play_hit(Bus& bus, double start, double velocity, const Hit& hit, Rng& rng) {
  const int rate = bus.rate();
  // Two high-pass poles: hats and snares need their low end gone, not just tilted.
  OnePole highpass_a(hit.highpass_hz, rate), highpass_b(hit.highpass_hz, rate), lowpass(hit.lowpass_hz, rate);
  Decay sweep(hit.sweep_s, rate), body_decay(hit.tone_decay_s, rate);
  BurstEnvelope noise_envelope(hit, rate);
  double phase = 0.0;
  bus.add(start, hit.length_s(), [&] {
    const double hz = hit.tone_end_hz + (hit.tone_hz - hit.tone_end_hz) * sweep.next();
    const double body = hit.tone_level * body_decay.next() * sine(phase);
    phase = advance_phase(phase, hz / rate);
    const double filtered = lowpass.lowpass(highpass_b.highpass(highpass_a.highpass(rng.noise())));
    return velocity * hit.gain * (body + hit.noise_level * noise_envelope.next() * filtered);
  });
}

Hit drum(double hz, double end_hz, double decay_s, double gain) {
  Hit hit;
  hit.tone_level = 1.0;
  hit.tone_hz = hz;
  hit.tone_end_hz = end_hz;
  hit.tone_decay_s = decay_s;
  hit.gain = gain;
  return hit;
}

// A kick: a sine swept from `hz` down to `end_hz`, with a noise click for its attack. The click is
// bright and long enough to reach the bands where the snare lives, so that beats 1 and 3 stand out
// in a spectral-flux onset envelope as much as 2 and 4 do and trackers do not halve the tempo.
Hit kick(double hz, double end_hz, double decay_s, double click, double gain) {
  Hit hit = drum(hz, end_hz, decay_s, gain);
  hit.sweep_s = 0.035;
  hit.noise_level = click;
  hit.noise_decay_s = kKickClickSeconds;
  hit.highpass_hz = kKickClickHighpassHz;
  return hit;
}

Hit noise_burst(double highpass_hz, double lowpass_hz, double decay_s, double gain) {
  Hit hit;
  hit.noise_level = 1.0;
  hit.highpass_hz = highpass_hz;
  hit.lowpass_hz = lowpass_hz;
  hit.noise_decay_s = decay_s;
  hit.gain = gain;
  return hit;
}

Hit snare(double tone_hz, double decay_s, double highpass_hz, double lowpass_hz, double gain) {
  Hit hit = noise_burst(highpass_hz, lowpass_hz, decay_s, gain);
  hit.tone_level = 0.5;
  hit.tone_hz = tone_hz * 1.2;
  hit.tone_end_hz = tone_hz;
  hit.tone_decay_s = 0.6 * decay_s;
  return hit;
}

Hit clap(double gain) {
  Hit hit = noise_burst(900.0, 4000.0, 0.15, gain);
  hit.bursts = 3;
  hit.burst_gap_s = 0.011;
  return hit;
}

Envelope envelope(double attack_s, double decay_s, double sustain, double release_s) {
  Envelope e;
  e.attack_s = attack_s;
  e.decay_s = decay_s;
  e.sustain = sustain;
  e.release_s = release_s;
  return e;
}

Tone tone(Wave wave, double cutoff_hz, const Envelope& env, double gain) {
  Tone t;
  t.wave = wave;
  t.cutoff_hz = cutoff_hz;
  t.envelope = env;
  t.gain = gain;
  return t;
}

Tone with_unison(Tone t, int voices, double detune_cents) {
  t.unison = voices;
  t.detune_cents = detune_cents;
  return t;
}

Tone with_filter_boost(Tone t, double boost, double decay_s) {
  t.cutoff_boost = boost;
  t.boost_decay_s = decay_s;
  return t;
}

// ------------------------------------------------------------------------------------------ styles

// Patterns are one bar of sixteenths: 'X' accent, 'x' normal, 'o' ghost, anything else a rest.
// Bass patterns name chord tones instead: r(oot), t(hird), f(ifth), o(ctave), upper case accented.
double hit_velocity(char c) {
  switch (c) {
    case 'X': return 1.0;
    case 'x': return 0.7;
    case 'o': return 0.35;
    default: return 0.0;
  }
}

bool is_hit(char c) { return hit_velocity(c) > 0.0; }

// An empty pattern is a silent instrument.
double drum_velocity(std::string_view pattern, int step) {
  return static_cast<size_t>(step) < pattern.size() ? hit_velocity(pattern[step]) : 0.0;
}

bool is_bass_note(char c) { return std::string_view("rtfoRTFO").find(c) != std::string_view::npos; }

// Which drum pattern a section plays.
enum Density { kSparse, kMain, kFull, kBridge, kDensities };

// Every pattern set keeps a kick or snare on each beat, so that the pulse is never in doubt.
struct DrumPatterns {
  std::string kick, snare, hat, open_hat, perc, perc2;
};

struct DrumKit {
  Hit kick, snare, hat, open_hat, perc, perc2, crash;
};

// Offbeats are pushed late: `ratio` of a pair's length goes to its first note (0.5 is straight),
// pairs of eighths (pairs_per_beat 1) or of sixteenths (2).
struct Swing {
  double ratio = 0.5;
  int pairs_per_beat = 1;

  double beat_fraction(double straight) const {
    const double scaled = straight * pairs_per_beat;
    const double pair = std::floor(scaled), x = scaled - pair;
    const double swung = x < 0.5 ? x * 2.0 * ratio : ratio + (x - 0.5) * 2.0 * (1.0 - ratio);
    return (pair + swung) / pairs_per_beat;
  }
};

using Scale = std::array<int, 7>;
using Progression = std::array<int, 4>;  // scale degrees from 0, one chord per bar

constexpr Scale kMajor = {0, 2, 4, 5, 7, 9, 11};
constexpr Scale kMinor = {0, 2, 3, 5, 7, 8, 10};
constexpr Scale kDorian = {0, 2, 3, 5, 7, 9, 10};

const std::vector<Progression> kMajorProgressions = {
    {0, 4, 5, 3}, {0, 5, 3, 4}, {3, 0, 4, 5}, {5, 3, 0, 4}, {1, 4, 0, 0}, {0, 3, 1, 4}};
const std::vector<Progression> kMinorProgressions = {
    {0, 5, 2, 6}, {0, 3, 4, 0}, {0, 6, 5, 6}, {5, 6, 0, 0}, {0, 3, 5, 4}, {0, 2, 3, 6}};
const std::vector<Progression> kDorianProgressions = {{0, 3, 0, 3}, {0, 0, 3, 3}, {0, 6, 3, 0}, {1, 0, 1, 0}};

struct StyleSound {
  Scale scale = kMajor;
  const std::vector<Progression>* progressions = &kMajorProgressions;
  Swing swing;
  DrumKit kit;
  std::array<DrumPatterns, kDensities> drums;
  Tone bass;
  std::string bass_verse, bass_chorus;
  double bass_gate = 0.9;  // fraction of the time to the next note that a note is held
  Tone chords;
  std::string chord_rhythm;
  double chord_gate = 0.9;
  bool sevenths = false;
  Tone lead;
  int arp_steps = 2;     // sixteenths per arpeggio note in the chorus
  int melody_steps = 4;  // sixteenths per melody note in the bridge
  double duck_depth = 0.2;  // how far kicks push the pitched instruments down (side-chain pumping)
};

DrumKit common_kit() {
  DrumKit kit;
  kit.hat = noise_burst(7000.0, 20000.0, 0.03, 0.22);
  kit.open_hat = noise_burst(6000.0, 20000.0, 0.22, 0.16);
  kit.crash = noise_burst(3500.0, 20000.0, 0.9, 0.25);
  return kit;
}

StyleSound pop() {
  StyleSound s;
  s.kit = common_kit();
  s.kit.kick = kick(150.0, 52.0, 0.18, 0.75, 1.0);
  s.kit.snare = snare(190.0, 0.13, 1200.0, 9000.0, 0.33);
  s.kit.perc = noise_burst(5000.0, 20000.0, 0.07, 0.2);  // tambourine
  s.kit.perc.bursts = 2;
  s.kit.perc.burst_gap_s = 0.008;
  s.drums[kSparse] = {"X.......X.......", "....X.......X...", "x.x.x.x.x.x.x.x.", "", "", ""};
  s.drums[kMain] = {"X.......X.......", "....X.......X...", "x.x.x.x.x.x.x.x.", "", "", ""};
  s.drums[kFull] = {"X.....x.X.......", "....X.......X...", "xoxoxoxoxoxoxoxo", "", "....x.......x...", ""};
  s.drums[kBridge] = {"X.......X.......", "....x.......x...", "", "", "x.x.x.x.x.x.x.x.", ""};
  s.bass = tone(Wave::kSaw, 350.0, envelope(0.005, 0.4, 0.6, 0.04), 0.5);
  s.bass = with_filter_boost(s.bass, 2.0, 0.08);
  s.bass.sub_level = 0.6;
  s.bass_verse = "r.......r...f...";
  s.bass_chorus = "r.r.r.r.r.r.r.r.";
  s.chords = with_unison(tone(Wave::kSaw, 1800.0, envelope(0.03, 1.0, 0.7, 0.2), 0.12), 3, 10.0);
  s.chord_rhythm = "X.......X.......";
  s.chord_gate = 0.95;
  s.lead = with_filter_boost(tone(Wave::kSquare, 2500.0, envelope(0.003, 0.15, 0.2, 0.05), 0.12), 2.0, 0.1);
  return s;
}

StyleSound hiphop() {
  StyleSound s;
  s.scale = kMinor;
  s.progressions = &kMinorProgressions;
  s.swing = {0.62, 1};
  s.kit = common_kit();
  s.kit.kick = kick(120.0, 45.0, 0.35, 0.6, 1.0);  // a long 808-like boom
  s.kit.snare = snare(180.0, 0.2, 900.0, 6000.0, 0.38);
  s.kit.hat.lowpass_hz = 9000.0;  // dusty
  s.kit.perc = drum(1800.0, 1700.0, 0.015, 0.25);  // rim click
  s.kit.perc.noise_level = 0.4;
  s.kit.perc.noise_decay_s = 0.01;
  s.kit.perc.highpass_hz = 2000.0;
  s.drums[kSparse] = {"X.......X.......", "....X.......X...", "x.x.x.x.x.x.x.x.", "", "", ""};
  s.drums[kMain] = {"X.....x.X.....x.", "....X.......X...", "x.x.x.x.x.x.x.x.", "", "", ""};
  s.drums[kFull] = {"X.....x.X.x...x.", "....X.......X...", "x.x.x.xox.x.x.xo", "", "", ""};
  s.drums[kBridge] = {"X.......X.......", "....X.......X...", "", "", "x.x.x.x.x.x.x.x.", ""};
  s.bass = tone(Wave::kSine, 800.0, envelope(0.005, 0.8, 0.5, 0.08), 0.6);
  s.bass_verse = "r.........r.....";
  s.bass_chorus = "r.....r...r.....";
  s.bass_gate = 0.95;
  s.chords = with_filter_boost(tone(Wave::kTriangle, 2500.0, envelope(0.004, 0.6, 0.35, 0.3), 0.11), 1.5, 0.3);
  s.chord_rhythm = "X.......x.......";
  s.sevenths = true;
  s.lead = tone(Wave::kTriangle, 3000.0, envelope(0.01, 0.3, 0.4, 0.1), 0.12);
  s.arp_steps = 4;
  s.melody_steps = 2;
  s.duck_depth = 0.15;
  return s;
}

StyleSound electro() {
  StyleSound s;
  s.scale = kMinor;
  s.progressions = &kMinorProgressions;
  s.kit = common_kit();
  s.kit.kick = kick(180.0, 50.0, 0.22, 0.8, 1.0);
  s.kit.snare = clap(0.3);
  s.kit.perc = noise_burst(5000.0, 20000.0, 0.35, 0.08);  // ride
  s.drums[kSparse] = {"X...X...X...X...", "", "..x...x...x...x.", "", "", ""};
  s.drums[kMain] = {"X...X...X...X...", "....X.......X...", "", "..x...x...x...x.", "", ""};
  s.drums[kFull] = {"X...X...X...X...", "....X.......X...", "oooooooooooooooo", "..X...X...X...X.", "", ""};
  s.drums[kBridge] = {"X...X...X...X...", "....X.......X...", "", "", "x.x.x.x.x.x.x.x.", ""};
  s.bass = with_unison(tone(Wave::kSaw, 250.0, envelope(0.003, 0.2, 0.5, 0.03), 0.45), 2, 8.0);
  s.bass = with_filter_boost(s.bass, 4.0, 0.06);
  s.bass_verse = "..r...r...r...r.";
  s.bass_chorus = "..r.o.r...r.o.r.";
  s.bass_gate = 0.8;
  s.chords = with_unison(tone(Wave::kSaw, 3000.0, envelope(0.01, 2.0, 0.8, 0.3), 0.09), 5, 18.0);
  s.chord_rhythm = "X...............";
  s.chord_gate = 1.0;
  s.lead = with_filter_boost(tone(Wave::kSaw, 3000.0, envelope(0.002, 0.1, 0.25, 0.03), 0.12), 2.0, 0.05);
  s.arp_steps = 1;
  s.melody_steps = 2;
  s.duck_depth = 0.65;
  return s;
}

StyleSound latin() {
  StyleSound s;
  s.kit = common_kit();
  s.kit.kick = kick(110.0, 60.0, 0.12, 0.8, 0.9);
  s.kit.snare = drum(800.0, 700.0, 0.03, 0.18);  // timbale rim
  s.kit.snare.noise_level = 0.5;
  s.kit.snare.noise_decay_s = 0.02;
  s.kit.snare.highpass_hz = 2000.0;
  s.kit.hat = noise_burst(4000.0, 10000.0, 0.045, 0.12);  // shaker
  s.kit.perc = drum(2500.0, 2500.0, 0.04, 0.3);            // clave
  s.kit.perc2 = drum(240.0, 200.0, 0.16, 0.45);            // conga
  s.kit.perc2.noise_level = 0.2;
  s.kit.perc2.noise_decay_s = 0.01;
  s.kit.perc2.highpass_hz = 1000.0;
  const std::string clave = "X..X..X...X.X...";  // 3-2 son clave
  s.drums[kSparse] = {"X...X...X...X...", "", "", "", clave, ""};
  s.drums[kMain] = {"X...X...X...X...", "", "xoxoxoxoxoxoxoxo", "", clave, "o...X...o...X.o."};
  s.drums[kFull] = {"X...X...X...X...", "....x.......x...", "xoxoxoxoxoxoxoxo", "", clave, "o...X...o...X.o."};
  s.drums[kBridge] = {"X...X...X...X...", "", "", "", clave, "X.o.X.o.X.o.X.o."};
  s.bass = tone(Wave::kTriangle, 600.0, envelope(0.01, 0.5, 0.6, 0.06), 0.55);
  s.bass.sub_level = 0.5;
  s.bass_verse = "......r.....f...";  // tumbao: the bass anticipates the next bar
  s.bass_chorus = "r.....r.....f...";
  s.bass_gate = 1.0;
  s.chords = with_filter_boost(tone(Wave::kSaw, 1500.0, envelope(0.002, 0.25, 0.15, 0.1), 0.07), 3.0, 0.08);
  s.chord_rhythm = "x..x..x...x..x..";  // piano montuno
  s.chord_gate = 0.6;
  s.lead = tone(Wave::kSine, 4000.0, envelope(0.001, 0.12, 0.0, 0.05), 0.14);  // marimba-like
  s.melody_steps = 2;
  s.duck_depth = 0.15;
  return s;
}

StyleSound funk() {
  StyleSound s;
  s.scale = kDorian;
  s.progressions = &kDorianProgressions;
  s.swing = {0.55, 2};
  s.kit = common_kit();
  s.kit.kick = kick(140.0, 55.0, 0.15, 0.75, 1.0);
  s.kit.snare = snare(200.0, 0.11, 1500.0, 10000.0, 0.35);
  s.kit.perc = drum(800.0, 800.0, 0.08, 0.2);  // cowbell
  s.kit.perc.noise_level = 0.0;
  s.drums[kSparse] = {"X.......X.......", "....X.......X...", "x.x.x.x.x.x.x.x.", "", "", ""};
  // The syncopated kicks are softer than those on the beat, or at fast tempi the two-beat
  // figure would outweigh the pulse.
  s.drums[kMain] = {"X..o....X.o..o..", "....X..o.o..X..o", "xoxoxoxoxoxoxoxo", "", "", ""};
  s.drums[kFull] = {"X..o....X.o..o..", "....X..o.o..X..o", "xoxoxoxoxoxoxoxo", "..............x.", "x...x...x...x...",
                    ""};
  s.drums[kBridge] = {"X.......X.......", "....X.......X...", "xoxoxoxoxoxoxoxo", "", "", ""};
  s.bass = with_filter_boost(tone(Wave::kSquare, 300.0, envelope(0.002, 0.2, 0.5, 0.03), 0.4), 3.0, 0.07);
  s.bass_verse = "r..o..r.r.fr..o.";
  s.bass_chorus = "r.ro..r.r.f.r.o.";
  s.bass_gate = 0.5;
  s.chords = tone(Wave::kOrgan, 4000.0, envelope(0.005, 0.1, 0.9, 0.03), 0.06);
  s.chord_rhythm = "..x..x....x..x..";
  s.chord_gate = 0.4;
  s.sevenths = true;
  s.lead = with_filter_boost(tone(Wave::kSaw, 2000.0, envelope(0.003, 0.2, 0.3, 0.05), 0.12), 3.0, 0.08);
  s.melody_steps = 2;
  s.duck_depth = 0.15;
  return s;
}

StyleSound style_sound(Style style) {
  switch (style) {
    case Style::kPop: return pop();
    case Style::kHipHop: return hiphop();
    case Style::kElectro: return electro();
    case Style::kLatin: return latin();
    case Style::kFunk: return funk();
  }
  throw Error("unknown Troupe-Synth style");
}

// ------------------------------------------------------------------------------------------ form

enum class Part { kIntro, kVerse, kChorus, kBridge, kOutro };

std::string part_label(Part part) {
  switch (part) {
    case Part::kIntro: return "intro";
    case Part::kVerse: return "verse";
    case Part::kChorus: return "chorus";
    case Part::kBridge: return "bridge";
    case Part::kOutro: return "outro";
  }
  return "";
}

// Intro, then verse/chorus pairs with a bridge before the third chorus, repeating; songs of three
// or more sections end on an outro.
Part part_of_section(size_t index, size_t count) {
  constexpr std::array<Part, 6> kCycle = {Part::kVerse, Part::kChorus, Part::kVerse,
                                          Part::kChorus, Part::kBridge, Part::kChorus};
  if (index == 0) return Part::kIntro;
  if (count >= 3 && index == count - 1) return Part::kOutro;
  return kCycle[(index - 1) % kCycle.size()];
}

// What plays in a part: the intro and outro are thin, the chorus is the fullest.
struct Arrangement {
  Density drums = kMain;
  double drum_level = 0.85;
  bool bass = true, arpeggio = false, melody = false, crash = false;
  bool held_chords = false;  // whole-bar pads instead of the style's chord rhythm
  double chord_level = 0.8;
};

Arrangement arrangement_of(Part part) {
  Arrangement a;
  switch (part) {
    case Part::kIntro:
    case Part::kOutro:
      a.drums = kSparse;
      a.drum_level = 0.6;
      a.bass = part == Part::kOutro;
      a.held_chords = true;
      a.chord_level = 0.6;
      break;
    case Part::kVerse: break;
    case Part::kChorus:
      a.drums = kFull;
      a.drum_level = 1.0;
      a.arpeggio = a.crash = true;
      a.chord_level = 1.0;
      break;
    case Part::kBridge:
      a.drums = kBridge;
      a.drum_level = 0.9;
      a.melody = a.crash = true;
      a.chord_level = 0.9;
      break;
  }
  return a;
}

// ------------------------------------------------------------------------------------------ rendering

struct Harmony {
  int bass_tonic = 0;   // MIDI note of the key's tonic in the bass register
  int chord_tonic = 0;  // ... in the chords' register; the lead plays two octaves above
  Progression verse{}, chorus{}, bridge{};

  const Progression& progression(Part part) const {
    return part == Part::kChorus ? chorus : part == Part::kBridge ? bridge : verse;
  }
};

// Renders one song bar by bar: drums on one bus, the pitched instruments on another that the kicks
// duck, then the two mixed and normalised.
class SongRenderer {
 public:
  explicit SongRenderer(const SongSpec& spec)
      : spec_(spec), sound_(style_sound(spec.style)), rng_(spec.seed), beat_s_(60.0 / spec.bpm),
        drums_(static_cast<size_t>(std::llround(spec.seconds * spec.sample_rate)), spec.sample_rate),
        music_(drums_.data().size(), spec.sample_rate) {
    vary_timbre();
    choose_harmony();
  }

  void render_section(const Section& section, Part part, bool last_section) {
    const Arrangement arrangement = arrangement_of(part);
    const int bars = static_cast<int>(std::ceil((section.end - section.start) / bar_s() - 1e-9));
    for (int i = 0; i < bars; ++i) {
      const int bar = section.first_bar + i;
      const bool fill = i == kBarsPerSection - 1 && !last_section;
      render_drums(bar, arrangement, i == 0 && arrangement.crash, fill);
      const int degree = harmony_.progression(part)[i % 4];
      if (arrangement.bass) render_bass(bar, degree, part == Part::kChorus ? sound_.bass_chorus : sound_.bass_verse);
      render_chords(bar, degree, arrangement);
      if (arrangement.arpeggio) render_arpeggio(bar, degree);
      if (arrangement.melody) render_melody(bar, degree);
    }
  }

  std::vector<float> mix() {
    duck_music();
    std::vector<float>& out = drums_.data();
    const std::vector<float>& music = music_.data();
    for (size_t i = 0; i < out.size(); ++i) out[i] += music[i];
    fade_end(out);
    normalise(out);
    return std::move(out);
  }

 private:
  double bar_s() const { return kBeatsPerBar * beat_s_; }
  double step_s() const { return beat_s_ / kStepsPerBeat; }
  double step_time(int bar, int step) const {
    const double straight = static_cast<double>(step % kStepsPerBeat) / kStepsPerBeat;
    return bar * bar_s() + (step / kStepsPerBeat + sound_.swing.beat_fraction(straight)) * beat_s_;
  }

  // Each song's instruments differ a little from its style's defaults, so that one style is not
  // one sound.
  void vary_timbre() {
    sound_.kit.kick.tone_hz *= rng_.uniform(0.9, 1.1);
    sound_.kit.snare.noise_decay_s *= rng_.uniform(0.8, 1.2);
    sound_.kit.hat.noise_decay_s *= rng_.uniform(0.8, 1.25);
    sound_.bass.cutoff_hz *= rng_.uniform(0.8, 1.25);
    sound_.chords.cutoff_hz *= rng_.uniform(0.75, 1.3);
    sound_.lead.cutoff_hz *= rng_.uniform(0.8, 1.25);
  }

  void choose_harmony() {
    constexpr int kBassLowest = 29, kChordLowest = 43;  // F1 and G2: keys fold into one octave above
    const int key = static_cast<int>(rng_.below(12));
    harmony_.bass_tonic = kBassLowest + (key + 12 - kBassLowest % 12) % 12;
    harmony_.chord_tonic = kChordLowest + (key + 12 - kChordLowest % 12) % 12;
    const std::vector<Progression>& table = *sound_.progressions;
    const size_t verse = rng_.below(table.size()), chorus = rng_.below(table.size());
    // The bridge takes a progression of its own so that it stands apart from the chorus.
    const size_t bridge = (chorus + 1 + rng_.below(table.size() - 1)) % table.size();
    harmony_.verse = table[verse];
    harmony_.chorus = table[chorus];
    harmony_.bridge = table[bridge];
  }

  // Semitones above the tonic of scale degree `degree` (which may pass the octave).
  int degree_semitones(int degree) const { return sound_.scale[degree % 7] + 12 * (degree / 7); }

  std::vector<int> chord_notes(int degree, int tonic) const {
    std::vector<int> notes;
    const int count = sound_.sevenths ? 4 : 3;
    for (int k = 0; k < count; ++k) notes.push_back(tonic + degree_semitones(degree + 2 * k));
    return notes;
  }

  double humanised(double velocity) { return velocity * (1.0 + kHumanizeVelocity * rng_.noise()); }

  void play_pattern(int bar, const std::string& pattern, const Hit& hit, double accent = 1.0) {
    for (int step = 0; step < kStepsPerBar; ++step) {
      const double velocity = drum_velocity(pattern, step);
      if (velocity > 0.0) play_hit(drums_, step_time(bar, step), humanised(accent * velocity), hit, rng_);
    }
  }

  void render_drums(int bar, const Arrangement& arrangement, bool crash, bool fill) {
    const DrumPatterns& p = sound_.drums[arrangement.drums];
    const DrumKit& kit = sound_.kit;
    const double level = arrangement.drum_level;
    play_pattern(bar, p.kick, kit.kick, level);
    play_pattern(bar, p.snare, kit.snare, level);
    play_pattern(bar, p.hat, kit.hat, level);
    play_pattern(bar, p.open_hat, kit.open_hat, level);
    play_pattern(bar, p.perc, kit.perc, level);
    play_pattern(bar, p.perc2, kit.perc2, level);
    for (int step = 0; step < kStepsPerBar; ++step) {
      if (drum_velocity(p.kick, step) > 0.0) kick_times_.push_back(step_time(bar, step));
    }
    if (crash) play_hit(drums_, step_time(bar, 0), level, kit.crash, rng_);
    // A rising snare run into the next section marks its boundary.
    if (fill) play_pattern(bar, ".............oxX", kit.snare, level);
  }

  int bass_note(char name, int degree) const {
    const int root = harmony_.bass_tonic + degree_semitones(degree) % 12;
    switch (std::tolower(static_cast<unsigned char>(name))) {
      case 't': return root + (degree_semitones(degree + 2) - degree_semitones(degree));
      case 'f': return root + (degree_semitones(degree + 4) - degree_semitones(degree));
      case 'o': return root + 12;
      default: return root;
    }
  }

  // A note lasts until the next one in the pattern (or the bar's end), times the gate.
  static int steps_to_next(const std::string& pattern, int step, bool (*is_note)(char)) {
    int next = step + 1;
    while (next < kStepsPerBar && !is_note(pattern[next])) ++next;
    return next - step;
  }

  void render_bass(int bar, int degree, const std::string& pattern) {
    for (int step = 0; step < kStepsPerBar; ++step) {
      if (!is_bass_note(pattern[step])) continue;
      const double hold = steps_to_next(pattern, step, is_bass_note) * step_s() * sound_.bass_gate;
      const double velocity = std::isupper(static_cast<unsigned char>(pattern[step])) ? 1.0 : 0.8;
      play_note(music_, step_time(bar, step), hold, bass_note(pattern[step], degree), velocity, sound_.bass, rng_);
    }
  }

  void render_chords(int bar, int degree, const Arrangement& arrangement) {
    static const std::string kHeld = "X...............";
    const std::string& rhythm = arrangement.held_chords ? kHeld : sound_.chord_rhythm;
    const double gate = arrangement.held_chords ? 1.0 : sound_.chord_gate;
    for (int step = 0; step < kStepsPerBar; ++step) {
      const double velocity = drum_velocity(rhythm, step);
      if (velocity == 0.0) continue;
      const double hold = steps_to_next(rhythm, step, is_hit) * step_s() * gate;
      for (int note : chord_notes(degree, harmony_.chord_tonic)) {
        play_note(music_, step_time(bar, step), hold, note, arrangement.chord_level * velocity, sound_.chords, rng_);
      }
    }
  }

  // Chord tones rising through two octaves above the chords, one every arp_steps sixteenths.
  void render_arpeggio(int bar, int degree) {
    const std::vector<int> tones = chord_notes(degree, harmony_.chord_tonic + 12);
    for (int step = 0, k = 0; step < kStepsPerBar; step += sound_.arp_steps, ++k) {
      const int note = tones[k % tones.size()] + 12 * ((k / tones.size()) % 2);
      const double hold = sound_.arp_steps * step_s() * 0.8;
      play_note(music_, step_time(bar, step), hold, note, step == 0 ? 1.0 : 0.75, sound_.lead, rng_);
    }
  }

  // A random walk over the scale that lands on the chord's root at each bar and rests now and then.
  void render_melody(int bar, int degree) {
    constexpr double kRestChance = 0.25;
    constexpr int kLowestDegree = 7, kHighestDegree = 16;  // degrees above the chords' tonic
    melody_degree_ = degree + 7 * ((melody_degree_ - degree + 3) / 7);
    melody_degree_ = std::clamp(melody_degree_, kLowestDegree, kHighestDegree);
    for (int step = 0; step < kStepsPerBar; step += sound_.melody_steps) {
      if (step > 0) {
        if (rng_.unit() < kRestChance) continue;
        melody_degree_ = std::clamp(melody_degree_ + static_cast<int>(rng_.below(5)) - 2, kLowestDegree,
                                    kHighestDegree);
      }
      const int note = harmony_.chord_tonic + 12 + degree_semitones(melody_degree_);
      const double hold = sound_.melody_steps * step_s() * 0.9;
      play_note(music_, step_time(bar, step), hold, note, 0.9, sound_.lead, rng_);
    }
  }

  // Side-chain pumping: each kick pulls the pitched bus down, which also sharpens the pulse.
  void duck_music() {
    std::vector<float>& music = music_.data();
    const int rate = music_.rate();
    for (size_t k = 0; k < kick_times_.size(); ++k) {
      const double until = k + 1 < kick_times_.size() ? kick_times_[k + 1] : spec_.seconds;
      const auto first = static_cast<size_t>(std::llround(kick_times_[k] * rate));
      const size_t end = std::min(music.size(), static_cast<size_t>(std::llround(until * rate)));
      const double attack_samples = kDuckAttackSeconds * rate;
      Decay release(kDuckReleaseSeconds, rate);
      for (size_t i = first; i < end; ++i) {
        const double n = static_cast<double>(i - first);
        const double shape = n < attack_samples ? n / attack_samples : release.next();
        music[i] *= static_cast<float>(1.0 - sound_.duck_depth * shape);
      }
    }
  }

  void fade_end(std::vector<float>& out) const {
    const auto fade = std::min(out.size(), static_cast<size_t>(kEndFadeSeconds * spec_.sample_rate));
    for (size_t i = 0; i < fade; ++i) out[out.size() - 1 - i] *= static_cast<float>(i) / static_cast<float>(fade);
  }

  static void normalise(std::vector<float>& out) {
    float peak = 0.0f;
    for (float v : out) peak = std::max(peak, std::abs(v));
    if (peak == 0.0f) return;
    const double scale = kSongPeak / peak;
    for (float& v : out) v = static_cast<float>(std::clamp(v * scale, -kSongPeak, kSongPeak));
  }

  SongSpec spec_;
  StyleSound sound_;
  Rng rng_;
  double beat_s_;
  Harmony harmony_;
  Bus drums_, music_;
  std::vector<double> kick_times_;
  int melody_degree_ = 7;
};

void check_spec(const SongSpec& spec) {
  if (!(spec.bpm > 0.0 && spec.bpm <= kMaxSongBpm)) {
    throw Error("song tempo " + std::to_string(spec.bpm) + " BPM is outside (0, 400]");
  }
  if (!(spec.seconds > 0.0 && spec.seconds <= kMaxSongSeconds)) {
    throw Error("song length " + std::to_string(spec.seconds) + " s is outside (0, 1200]");
  }
  if (spec.sample_rate < kMinSongSampleRate || spec.sample_rate > kMaxSongSampleRate) {
    throw Error("song sample rate " + std::to_string(spec.sample_rate) + " Hz is outside [8000, 192000]");
  }
  style_name(spec.style);  // throws for a value outside the enum
}

void fill_grid(Song& song) {
  const double beat_s = 60.0 / song.spec.bpm, bar_s = kBeatsPerBar * beat_s;
  for (size_t k = 0; k * beat_s < song.spec.seconds; ++k) {
    song.beat_times.push_back(k * beat_s);
    if (k % kBeatsPerBar == 0) song.downbeat_times.push_back(k * beat_s);
  }
  const auto bars = static_cast<int>(song.downbeat_times.size());
  for (int first_bar = 0; first_bar < bars; first_bar += kBarsPerSection) {
    Section section;
    section.first_bar = first_bar;
    section.start = first_bar * bar_s;
    section.end = std::min(song.spec.seconds, (first_bar + kBarsPerSection) * bar_s);
    song.sections.push_back(section);
  }
}

}  // namespace

Song synthesize_song(const SongSpec& spec) {
  check_spec(spec);
  Song song;
  song.spec = spec;
  song.sample_rate = spec.sample_rate;
  fill_grid(song);
  SongRenderer renderer(spec);
  for (size_t i = 0; i < song.sections.size(); ++i) {
    const Part part = part_of_section(i, song.sections.size());
    song.sections[i].label = part_label(part);
    renderer.render_section(song.sections[i], part, i + 1 == song.sections.size());
  }
  song.samples = renderer.mix();
  return song;
}

SongSpec random_song_spec(uint64_t seed, double seconds, std::optional<Style> style) {
  Rng rng(seed);
  SongSpec spec;
  // The style is always drawn, so that giving it changes nothing else about the spec.
  const Style drawn = kAllStyles[rng.below(kAllStyles.size())];
  spec.style = style.value_or(drawn);
  spec.bpm = rng.uniform(kMinRandomBpm, kMaxRandomBpm);
  spec.seconds = seconds;
  spec.seed = rng.raw();
  return spec;
}

}  // namespace troupe::synth
