#include "synth/song_renderer.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <string>

#include "synth/instruments.h"
#include "synth/random.h"
#include "synth/step_patterns.h"
#include "synth/style_sounds.h"

namespace troupe::synth::sound {
namespace {

constexpr double kHumanizeVelocity = 0.08;     // ± fraction of each drum hit's velocity
constexpr double kDuckAttackSeconds = 0.005;
constexpr double kDuckReleaseSeconds = 0.12;
constexpr double kEndFadeSeconds = 0.02;  // no click where the song is cut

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

}  // namespace

std::vector<float> render_song(const SongSpec& spec, const std::vector<Section>& sections,
                               const std::vector<Part>& parts) {
  SongRenderer renderer(spec);
  for (size_t i = 0; i < sections.size(); ++i) renderer.render_section(sections[i], parts[i], i + 1 == sections.size());
  return renderer.mix();
}

}  // namespace troupe::synth::sound
