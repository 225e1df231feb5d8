#pragma once
// The song's instruments: pitched tones (detuned oscillators through a low-pass that can open at the
// note's start) and drum hits (a swept sine plus filtered noise bursts), the helpers that build the
// styles' kits and tones, and the two calls that play a note or a hit onto a bus.
#include "synth/dsp.h"
#include "synth/random.h"

namespace troupe::synth::sound {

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

// Plays MIDI note `midi` from `start`, held `hold_s` seconds and then released as the tone's envelope says.
void play_note(Bus& bus, double start, double hold_s, double midi, double velocity, const Tone& tone, Rng& rng);

// A drum: a sine whose pitch sweeps down (a kick's body, a tom, a clave) plus band-limited noise
// (snare wires, hats, a kick's click), the noise in one or more bursts (a clap's several hands).
struct Hit {
  double tone_level = 0.0, tone_hz = 0.0, tone_end_hz = 0.0, sweep_s = 0.03, tone_decay_s = 0.1;
  double noise_level = 0.0, noise_decay_s = 0.05, highpass_hz = 0.0, lowpass_hz = 20000.0;
  int bursts = 1;
  double burst_gap_s = 0.01;
  double gain = 1.0;

  // Seconds until the hit has died away.
  double length_s() const;
};

void play_hit(Bus& bus, double start, double velocity, const Hit& hit, Rng& rng);

// Building blocks for the styles' kits: a pitched drum, a kick with a click, a noise burst (hats,
// shakers, cymbals), a snare (noise over a short tone) and a clap (three bursts).
Hit drum(double hz, double end_hz, double decay_s, double gain);
// A kick: a sine swept from `hz` down to `end_hz`, with a noise click for its attack. The click is
// bright and long enough to reach the bands where the snare lives, so that beats 1 and 3 stand out
// in a spectral-flux onset envelope as much as 2 and 4 do and trackers do not halve the tempo.
Hit kick(double hz, double end_hz, double decay_s, double click, double gain);
Hit noise_burst(double highpass_hz, double lowpass_hz, double decay_s, double gain);
Hit snare(double tone_hz, double decay_s, double highpass_hz, double lowpass_hz, double gain);
Hit clap(double gain);

// ... and for their tones.
Envelope envelope(double attack_s, double decay_s, double sustain, double release_s);
Tone tone(Wave wave, double cutoff_hz, const Envelope& env, double gain);
Tone with_unison(Tone t, int voices, double detune_cents);
Tone with_filter_boost(Tone t, double boost, double decay_s);

}  // namespace troupe::synth::sound
