#include "synth/instruments.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace troupe::synth::sound {
namespace {

constexpr size_t kFilterUpdateSamples = 16;   // a swept cut-off changes slowly enough to update in blocks
constexpr double kHitTailTimeConstants = 6.0;  // a decay is cut after 6 time constants (-52 dB)
constexpr double kKickClickSeconds = 0.04;
constexpr double kKickClickHighpassHz = 800.0;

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

}  // namespace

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

double Hit::length_s() const {
  const double ring_s = std::max(tone_level > 0.0 ? tone_decay_s : 0.0, noise_level > 0.0 ? noise_decay_s : 0.0);
  return kHitTailTimeConstants * ring_s + (bursts - 1) * burst_gap_s;
}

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

}  // namespace troupe::synth::sound
