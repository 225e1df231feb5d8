#include "synth/style_sounds.h"

#include "core/error.h"

namespace troupe::synth::sound {

const std::vector<Progression> kMajorProgressions = {
    {0, 4, 5, 3}, {0, 5, 3, 4}, {3, 0, 4, 5}, {5, 3, 0, 4}, {1, 4, 0, 0}, {0, 3, 1, 4}};

namespace {

const std::vector<Progression> kMinorProgressions = {
    {0, 5, 2, 6}, {0, 3, 4, 0}, {0, 6, 5, 6}, {5, 6, 0, 0}, {0, 3, 5, 4}, {0, 2, 3, 6}};
const std::vector<Progression> kDorianProgressions = {{0, 3, 0, 3}, {0, 0, 3, 3}, {0, 6, 3, 0}, {1, 0, 1, 0}};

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

}  // namespace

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

}  // namespace troupe::synth::sound
