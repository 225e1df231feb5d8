#pragma once
// The songs of Troupe-Synth: drums, bass, chords and a lead synthesised from scratch, so the
// dataset's music carries no licence and its beats, bars and sections are known exactly.
//
// A song is 4/4 at one tempo, its first beat at t = 0, cut into sections of 8 bars labelled
// intro, verse, chorus, bridge and outro. The style picks the drum patterns, the instruments'
// timbres and the chord progressions; the sections differ in density (a sparse intro, a full
// chorus) so that their boundaries can be heard. Everything is a function of the spec: the
// same seed gives the same samples on every standard library.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "synth/styles.h"

namespace troupe::synth {

struct SongSpec {
  Style style = Style::kPop;
  double bpm = 120.0;
  double seconds = 30.0;
  uint64_t seed = 0;
  int sample_rate = 44100;
};

// One stretch of 8 bars (the last may be shorter), in seconds.
struct Section {
  double start = 0, end = 0;
  int first_bar = 0;
  std::string label;  // "intro", "verse", "chorus", "bridge" or "outro"
};

struct Song {
  std::vector<float> samples;  // mono, peak at most kSongPeak
  int sample_rate = 0;
  SongSpec spec;
  std::vector<double> beat_times;      // seconds, every quarter note from t = 0 to the end
  std::vector<double> downbeat_times;  // the first beat of each bar
  std::vector<Section> sections;       // contiguous, covering [0, spec.seconds]
};

constexpr double kMinRandomBpm = 80.0;
constexpr double kMaxRandomBpm = 160.0;
constexpr double kMaxSongBpm = 400.0;
constexpr double kMaxSongSeconds = 20 * 60;
constexpr int kMinSongSampleRate = 8000;
constexpr int kBeatsPerBar = 4;
constexpr int kBarsPerSection = 8;
constexpr double kSongPeak = 0.9;

// Throws troupe::Error for a bpm outside (0, 400], a length outside (0, 20 min] or a sample
// rate below 8000 Hz.
Song synthesize_song(const SongSpec& spec);

// A spec of the given length: the style uniform over kAllStyles unless given, the bpm uniform
// in [80, 160], the song's own seed drawn from `seed`. Deterministic in `seed`.
SongSpec random_song_spec(uint64_t seed, double seconds, std::optional<Style> style = std::nullopt);

}  // namespace troupe::synth
