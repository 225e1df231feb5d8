// Troupe-Synth songs checked against independent truth: the project's own beat tracker must find
// their tempo and beats, the grid and sections must follow from the tempo, and the styles and
// sections must differ in measurable ways.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <numeric>
#include <set>

#include "audio/features.h"
#include "audio/wav_write.h"
#include "core/error.h"
#include "synth/music.h"

namespace troupe::synth {
namespace {

Song song_of(Style style, double bpm, double seconds, uint64_t seed = 7, int rate = 22050) {
  SongSpec spec;
  spec.style = style;
  spec.bpm = bpm;
  spec.seconds = seconds;
  spec.seed = seed;
  spec.sample_rate = rate;
  return synthesize_song(spec);
}

double rms(const std::vector<float>& x, size_t begin, size_t end) {
  double sum = 0.0;
  for (size_t i = begin; i < end; ++i) sum += static_cast<double>(x[i]) * x[i];
  return std::sqrt(sum / static_cast<double>(end - begin));
}

// rms of the first difference over rms: for a sine of frequency f this is 2·sin(π f / rate), so it
// rises with the spectral centroid.
double brightness(const std::vector<float>& x) {
  double diff = 0.0, level = 0.0;
  for (size_t i = 1; i < x.size(); ++i) {
    diff += std::pow(static_cast<double>(x[i]) - x[i - 1], 2);
    level += static_cast<double>(x[i]) * x[i];
  }
  return std::sqrt(diff / level);
}

// Per sixteenth-note window of the bar, the mean rise in log energy over the previous window,
// normalised to unit length: where in the bar the onsets of `x` fall.
std::vector<double> rhythm_profile(const Song& song, const std::vector<float>& x) {
  constexpr int kSteps = 16;
  const double step_s = 60.0 / song.spec.bpm / 4.0;
  std::vector<double> profile(kSteps, 0.0);
  double previous = 0.0;
  for (int k = 0; (k + 1) * step_s < song.spec.seconds; ++k) {
    const auto begin = static_cast<size_t>(k * step_s * song.sample_rate);
    const auto end = static_cast<size_t>((k + 1) * step_s * song.sample_rate);
    const double level = std::log(rms(x, begin, end) + 1e-6);
    if (k > 0) profile[k % kSteps] += std::max(0.0, level - previous);
    previous = level;
  }
  const double norm = std::sqrt(std::inner_product(profile.begin(), profile.end(), profile.begin(), 0.0));
  for (double& v : profile) v /= norm;
  return profile;
}

// The kick and bass register: a one-pole low-pass at 200 Hz.
std::vector<float> low_band(const std::vector<float>& x, int rate) {
  const double a = 1.0 - std::exp(-2.0 * M_PI * 200.0 / rate);
  std::vector<float> y(x.size());
  double state = 0.0;
  for (size_t i = 0; i < x.size(); ++i) y[i] = static_cast<float>(state += a * (x[i] - state));
  return y;
}

// Snares, hats and attacks: the first difference, a gentle high-pass.
std::vector<float> high_band(const std::vector<float>& x) {
  std::vector<float> y(x.size(), 0.0f);
  for (size_t i = 1; i < x.size(); ++i) y[i] = x[i] - x[i - 1];
  return y;
}

// Where the low and the high band's onsets fall in the bar, as one unit vector.
std::vector<double> rhythm_signature(const Song& song) {
  std::vector<double> low = rhythm_profile(song, low_band(song.samples, song.sample_rate));
  const std::vector<double> high = rhythm_profile(song, high_band(song.samples));
  low.insert(low.end(), high.begin(), high.end());
  for (double& v : low) v /= std::sqrt(2.0);
  return low;
}

std::string error_of(const SongSpec& spec) {
  try {
    synthesize_song(spec);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(SynthesizeSong, RejectsBadTempoLengthAndRate) {
  SongSpec good;
  good.seconds = 1.0;
  const auto with = [&](const std::function<void(SongSpec&)>& change) {
    SongSpec spec = good;
    change(spec);
    return error_of(spec);
  };
  EXPECT_EQ(error_of(good), "");
  for (double bpm : {0.0, -10.0, 400.5, std::nan("")}) {
    EXPECT_NE(with([&](SongSpec& s) { s.bpm = bpm; }).find("tempo"), std::string::npos) << bpm;
  }
  EXPECT_EQ(with([](SongSpec& s) { s.bpm = 400.0; }), "");
  for (double seconds : {0.0, -1.0, 20 * 60 + 0.5, std::nan("")}) {
    EXPECT_NE(with([&](SongSpec& s) { s.seconds = seconds; }).find("length"), std::string::npos) << seconds;
  }
  EXPECT_NE(with([](SongSpec& s) { s.sample_rate = 7999; }).find("sample rate"), std::string::npos);
}

TEST(RandomSongSpec, IsDeterministicUniformInRangeAndCoversEveryStyle) {
  std::set<Style> styles;
  std::set<uint64_t> seeds;
  double lowest = kMaxRandomBpm, highest = kMinRandomBpm;
  for (uint64_t seed = 0; seed < 300; ++seed) {
    const SongSpec spec = random_song_spec(seed, 12.5);
    const SongSpec again = random_song_spec(seed, 12.5);
    EXPECT_EQ(spec.style, again.style);
    EXPECT_EQ(spec.bpm, again.bpm);
    EXPECT_EQ(spec.seed, again.seed);
    EXPECT_EQ(spec.seconds, 12.5);
    EXPECT_GE(spec.bpm, kMinRandomBpm);
    EXPECT_LE(spec.bpm, kMaxRandomBpm);
    lowest = std::min(lowest, spec.bpm);
    highest = std::max(highest, spec.bpm);
    styles.insert(spec.style);
    seeds.insert(spec.seed);
    // Naming the style changes nothing else.
    const SongSpec funk = random_song_spec(seed, 12.5, Style::kFunk);
    EXPECT_EQ(funk.style, Style::kFunk);
    EXPECT_EQ(funk.bpm, spec.bpm);
    EXPECT_EQ(funk.seed, spec.seed);
  }
  EXPECT_EQ(styles.size(), kAllStyles.size());
  EXPECT_EQ(seeds.size(), 300u);
  EXPECT_LT(lowest, kMinRandomBpm + 5.0);  // 300 uniform draws leave no 5-BPM gap at either end
  EXPECT_GT(highest, kMaxRandomBpm - 5.0);
}

TEST(SynthesizeSong, BeatsBarsAndSectionsFollowTheTempo) {
  const double bpm = 137.0, seconds = 75.0;
  const Song song = song_of(Style::kPop, bpm, seconds, 11, 8000);
  const double beat_s = 60.0 / bpm, bar_s = 4 * beat_s;
  ASSERT_EQ(song.beat_times.size(), static_cast<size_t>(std::ceil(seconds / beat_s)));
  for (size_t k = 0; k < song.beat_times.size(); ++k) EXPECT_NEAR(song.beat_times[k], k * beat_s, 1e-9);
  ASSERT_EQ(song.downbeat_times.size(), (song.beat_times.size() + 3) / 4);
  for (size_t b = 0; b < song.downbeat_times.size(); ++b) EXPECT_EQ(song.downbeat_times[b], song.beat_times[4 * b]);

  const std::vector<std::string> form = {"intro", "verse", "chorus", "verse", "chorus", "outro"};
  ASSERT_EQ(song.sections.size(), form.size());  // 75 s is 42.8 bars: five sections of 8 and one of 2.8
  for (size_t i = 0; i < song.sections.size(); ++i) {
    const Section& section = song.sections[i];
    EXPECT_EQ(section.label, form[i]);
    EXPECT_EQ(section.first_bar, static_cast<int>(8 * i));
    EXPECT_NEAR(section.start, 8 * i * bar_s, 1e-9);
    if (i + 1 < song.sections.size()) {
      EXPECT_EQ(section.end, song.sections[i + 1].start);
      EXPECT_NEAR(section.end - section.start, 8 * bar_s, 1e-9);
    }
  }
  EXPECT_EQ(song.sections.front().start, 0.0);
  EXPECT_EQ(song.sections.back().end, seconds);
}

TEST(SynthesizeSong, IsDeterministicInItsSeed) {
  const Song a = song_of(Style::kLatin, 104.0, 6.0, 42);
  const Song b = song_of(Style::kLatin, 104.0, 6.0, 42);
  const Song c = song_of(Style::kLatin, 104.0, 6.0, 43);
  EXPECT_EQ(a.samples, b.samples);
  ASSERT_EQ(a.samples.size(), c.samples.size());
  double difference = 0.0;
  for (size_t i = 0; i < a.samples.size(); ++i) difference += std::abs(a.samples[i] - c.samples[i]);
  EXPECT_GT(difference / static_cast<double>(a.samples.size()), 0.01);
}

TEST(SynthesizeSong, EveryStyleIsFiniteLoudAndPeaksAtMostPointNine) {
  for (Style style : kAllStyles) {
    for (int rate : {8000, 44100}) {
      const Song song = song_of(style, 123.0, 9.0, 5, rate);
      EXPECT_EQ(song.sample_rate, rate);
      ASSERT_EQ(song.samples.size(), static_cast<size_t>(9 * rate)) << style_name(style);
      float peak = 0.0f;
      for (float v : song.samples) {
        ASSERT_TRUE(std::isfinite(v)) << style_name(style);
        peak = std::max(peak, std::abs(v));
      }
      EXPECT_LE(peak, 0.9f) << style_name(style);
      EXPECT_GE(peak, 0.89f) << style_name(style);  // normalised, not merely quiet
      EXPECT_GT(rms(song.samples, 0, song.samples.size()), 0.04) << style_name(style);
    }
  }
}

// A stretch of a song as a song of its own: samples and beats from `start` for `seconds`.
Song excerpt(const Song& song, double start, double seconds) {
  Song part = song;
  const auto first = static_cast<size_t>(std::lround(start * song.sample_rate));
  const auto count = static_cast<size_t>(std::lround(seconds * song.sample_rate));
  part.samples.assign(song.samples.begin() + first, song.samples.begin() + first + count);
  part.spec.seconds = seconds;
  part.beat_times.clear();
  for (double beat : song.beat_times) {
    if (beat >= start - 1e-9 && beat < start + seconds) part.beat_times.push_back(beat - start);
  }
  return part;
}

// Where our tracker reports the beats of an ideal signal, short noise clicks on the beat grid: a
// constant latency of about one frame, which the song's beats are then compared net of.
double tracker_latency(const Song& song) {
  std::vector<float> clicks(song.samples.size(), 0.0f);
  uint32_t noise = 12345;
  for (double beat : song.beat_times) {
    const auto first = static_cast<size_t>(std::lround(beat * song.sample_rate));
    for (size_t i = 0; i < 200 && first + i < clicks.size(); ++i) {
      noise = noise * 1664525u + 1013904223u;
      const double white = (noise >> 8) / 8388608.0 - 1.0;
      clicks[first + i] = static_cast<float>(0.8 * std::exp(-static_cast<double>(i) / 40.0) * white);
    }
  }
  const audio::BeatTrack track = audio::edge_beats(audio::Audio{clicks, song.sample_rate}, song.spec.bpm);
  std::vector<double> offsets;
  for (size_t frame : track.beats) {
    const double t = frame / audio::kEdgeFps;
    const auto nearest = std::min_element(song.beat_times.begin(), song.beat_times.end(),
                                          [&](double a, double b) { return std::abs(a - t) < std::abs(b - t); });
    offsets.push_back(t - *nearest);
  }
  std::nth_element(offsets.begin(), offsets.begin() + offsets.size() / 2, offsets.end());
  return offsets[offsets.size() / 2];
}

// Writes `song` as a WAV, tracks it from the file and checks tempo and beats against the truth.
void expect_tracked(const Song& song, const std::string& what) {
  constexpr double kTolerance = 0.07;
  const std::string path = ::testing::TempDir() + "troupe-synth-beats.wav";
  audio::write_wav_pcm16(path, song.samples, song.sample_rate);
  const audio::BeatTrack track = audio::file_beats(path);
  std::filesystem::remove(path);
  // Tempo lags are whole frames at 30 fps, so 158 BPM can only come out as 150 or 163.6.
  EXPECT_NEAR(track.tempo_bpm / song.spec.bpm, 1.0, 0.05) << what << ": " << track.tempo_bpm;

  const double latency = tracker_latency(song);
  ASSERT_LT(std::abs(latency), kTolerance) << what;
  // librosa's tracker never puts a beat at t = 0 and trims the last ones, clicks or not.
  const std::vector<double> inner(song.beat_times.begin() + 1, song.beat_times.end() - 2);
  size_t found = 0;
  for (double beat : inner) {
    found += std::any_of(track.beats.begin(), track.beats.end(), [&](size_t frame) {
      return std::abs(frame / audio::kEdgeFps - latency - beat) <= kTolerance;
    });
  }
  EXPECT_GE(found, 0.9 * inner.size()) << what << ": " << found << " of " << inner.size();
}

// 20 s from the start (the sparse intro) and 20 s from the first chorus (the densest part).
TEST(SongBeats, OurTrackerFindsTheTempoAndBeatsOfEveryStyleAndSection) {
  constexpr double kExcerptSeconds = 20.0;
  for (Style style : kAllStyles) {
    for (double bpm : {81.0, 118.0, 158.0}) {
      const double section_s = kBarsPerSection * kBeatsPerBar * 60.0 / bpm, chorus_start = 2 * section_s;
      // One section more than the chorus needs, so that the last is not an outro.
      const Song song = song_of(style, bpm, chorus_start + std::max(section_s, kExcerptSeconds) + 1.0, 21, 16000);
      ASSERT_EQ(song.sections[2].label, "chorus");
      const std::string what = style_name(style) + " at " + std::to_string(bpm) + " BPM";
      expect_tracked(excerpt(song, 0.0, kExcerptSeconds), what + ", intro");
      expect_tracked(excerpt(song, chorus_start, kExcerptSeconds), what + ", chorus");
    }
  }
}

TEST(Styles, DifferInRhythmOrBrightness) {
  std::vector<Song> songs;
  for (Style style : kAllStyles) songs.push_back(song_of(style, 120.0, 40.0));
  for (size_t a = 0; a < songs.size(); ++a) {
    for (size_t b = a + 1; b < songs.size(); ++b) {
      const std::vector<double> sa = rhythm_signature(songs[a]), sb = rhythm_signature(songs[b]);
      const double similarity = std::inner_product(sa.begin(), sa.end(), sb.begin(), 0.0);
      const double brightness_ratio = brightness(songs[a].samples) / brightness(songs[b].samples);
      EXPECT_TRUE(similarity < 0.95 || std::abs(std::log(brightness_ratio)) > std::log(1.25))
          << style_name(songs[a].spec.style) << " vs " << style_name(songs[b].spec.style) << ": rhythm similarity "
          << similarity << ", brightness ratio " << brightness_ratio;
    }
  }
}

TEST(Sections, GrowFromASparseIntroToAFullChorus) {
  for (Style style : kAllStyles) {
    const Song song = song_of(style, 150.0, 40.0, 3, 16000);
    ASSERT_GE(song.sections.size(), 3u);
    std::map<std::string, double> level;
    for (const Section& section : song.sections) {
      const auto begin = static_cast<size_t>(section.start * song.sample_rate);
      const auto end = static_cast<size_t>(section.end * song.sample_rate);
      level[section.label] = rms(song.samples, begin, end);
    }
    EXPECT_GT(level["verse"], 1.15 * level["intro"]) << style_name(style);
    EXPECT_GT(level["chorus"], 1.3 * level["intro"]) << style_name(style);
    EXPECT_GT(level["chorus"], level["verse"]) << style_name(style);
  }
}

}  // namespace
}  // namespace troupe::synth
