#include "synth/music.h"

#include <algorithm>
#include <string>
#include <vector>

#include "core/error.h"
#include "synth/random.h"
#include "synth/song_form.h"
#include "synth/song_renderer.h"

// The entry points: a song's spec is checked, its beat grid and sections laid out, each section given its
// part in the song's form, and the samples rendered (synth/song_renderer.h).
namespace troupe::synth {

namespace {

constexpr int kMaxSongSampleRate = 192000;  // 20 minutes at this rate already need ~2 GB while rendering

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
  std::vector<sound::Part> parts;
  for (size_t i = 0; i < song.sections.size(); ++i) {
    parts.push_back(sound::part_of_section(i, song.sections.size()));
    song.sections[i].label = sound::part_label(parts.back());
  }
  song.samples = sound::render_song(spec, song.sections, parts);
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
