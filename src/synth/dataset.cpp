#include "synth/dataset.h"

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <sstream>

#include "audio/wav_write.h"
#include "control/assignment.h"
#include "control/path_planner.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/parallel.h"
#include "data/aioz.h"
#include "motion/up_axis.h"
#include "synth/choreography.h"
#include "synth/music.h"
#include "synth/random.h"

namespace troupe::synth {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kFps = 30.0;
constexpr int kPlanAttempts = 8;
constexpr int kTransitionBars = 2;   // the group moves to a section's formation in the 2 bars before it
constexpr int kSwapFirstBar = 2;     // swaps run over bars 2-3 of a section, clear of the transitions
constexpr int kSwapBars = 2;
constexpr double kSwapProbability = 0.5;
constexpr double kCanonProbability = 0.35;
constexpr double kMinSpacing = 1.1, kMaxSpacing = 1.6;  // >= sqrt(2) x 0.5 m: straight transitions stay clear
constexpr double kCentreShiftX = 1.0, kCentreShiftY = 0.5;
// The planner spaces the paths; the dancers' pelvises sway a few centimetres off them, so the
// paths keep this much more than the promised minimum distance between roots.
constexpr double kSwayMargin = 0.1;

// What was decided for one section, kept for the annotations.
struct SectionFormation {
  std::string preset;
  double spacing = 1;
  control::Point centre;
};

struct GroupPlan {
  std::vector<SectionFormation> sections;
  std::vector<control::Keyframe> keys;
  std::vector<control::SwapEvent> swaps;
  control::Trajectories paths;
};

double bar_seconds(const Song& song) { return kBeatsPerBar * 60.0 / song.spec.bpm; }

control::Formation placed(const SectionFormation& choice, int dancers) {
  control::Formation formation = control::preset_formation(choice.preset, dancers, choice.spacing);
  for (auto& p : formation) {
    p.x += choice.centre.x;
    p.y += choice.centre.y;
  }
  return formation;
}

// Where the dancers stand after the swaps in [since, before).
control::Formation after_swaps(control::Formation positions, const std::vector<control::SwapEvent>& swaps, double since,
                               double before) {
  for (const auto& swap : swaps) {
    if (swap.start >= since && swap.end <= before) std::swap(positions[swap.a], positions[swap.b]);
  }
  return positions;
}

SectionFormation random_section(Rng& random, const std::string& previous) {
  const auto& names = control::preset_names();
  SectionFormation choice;
  do {
    choice.preset = names[random.below(names.size())];
  } while (choice.preset == previous && names.size() > 1);
  choice.spacing = random.uniform(kMinSpacing, kMaxSpacing);
  choice.centre = {random.uniform(-kCentreShiftX, kCentreShiftX), random.uniform(-kCentreShiftY, kCentreShiftY)};
  return choice;
}

// One random plan of formations and swaps; plan_paths throws when it cannot be danced safely.
GroupPlan random_group_plan(const Song& song, int dancers, int64_t frames, double min_distance, Rng& random) {
  GroupPlan plan;
  control::Formation current;
  double last_key_time = 0;
  for (size_t k = 0; k < song.sections.size(); ++k) {
    const Section& section = song.sections[k];
    plan.sections.push_back(random_section(random, k ? plan.sections.back().preset : ""));
    control::Formation target = placed(plan.sections.back(), dancers);
    if (k > 0) {
      const control::Formation from = after_swaps(current, plan.swaps, last_key_time, section.start);
      const std::vector<int> slot = control::assign_slots(from, target);
      control::Formation assigned(static_cast<size_t>(dancers));
      for (int d = 0; d < dancers; ++d) assigned[static_cast<size_t>(d)] = target[static_cast<size_t>(slot[d])];
      target = assigned;
    }
    plan.keys.push_back({section.start, target, k ? kTransitionBars * bar_seconds(song) : -1.0});
    current = target;
    last_key_time = section.start;
    const double swap_start = section.start + kSwapFirstBar * bar_seconds(song);
    const double swap_end = swap_start + kSwapBars * bar_seconds(song);
    const double next_move = section.end - kTransitionBars * bar_seconds(song);
    if (dancers >= 2 && swap_end <= next_move && random.unit() < kSwapProbability) {
      const int a = static_cast<int>(random.below(static_cast<size_t>(dancers)));
      const int b = (a + 1 + static_cast<int>(random.below(static_cast<size_t>(dancers - 1)))) % dancers;
      plan.swaps.push_back({a, b, swap_start, swap_end});
    }
  }
  control::PlannerOptions options;
  options.fps = kFps;
  options.min_distance = min_distance + kSwayMargin;
  plan.paths = control::plan_paths(plan.keys, plan.swaps, static_cast<int>(frames), options);
  return plan;
}

GroupPlan group_plan(const Song& song, int dancers, int64_t frames, double min_distance, Rng& random) {
  for (int attempt = 0; attempt + 1 < kPlanAttempts; ++attempt) {
    try {
      return random_group_plan(song, dancers, frames, min_distance, random);
    } catch (const Error&) {
      // This draw cannot be danced safely (too fast, or paths too close): draw another.
    }
  }
  return random_group_plan(song, dancers, frames, min_distance, random);  // its error says why
}

torch::Tensor path_of(const control::Trajectories& paths, int dancer) {
  auto path = torch::empty({paths.frames, 2}, torch::kFloat64);
  auto a = path.accessor<double, 2>();
  for (int t = 0; t < paths.frames; ++t) {
    a[t][0] = paths.at(dancer, t).x;
    a[t][1] = paths.at(dancer, t).y;
  }
  return path;
}

struct GroupMotion {
  motion::SmplMotion zup;  // (P, T, 24, 3), (P, T, 3)
  bool canon = false;
  int canon_beats = 0;
};

GroupMotion dance(const Song& song, const GroupPlan& plan, int dancers, int64_t frames, Rng& random) {
  GroupMotion group;
  group.canon = random.unit() < kCanonProbability;
  group.canon_beats = group.canon ? 1 + static_cast<int>(random.below(2)) : 0;
  ChoreographySpec spec;
  spec.style = song.spec.style;
  spec.beat_times = song.beat_times;
  spec.beats_per_bar = kBeatsPerBar;
  for (const auto& section : song.sections) spec.section_first_bars.push_back(section.first_bar);
  spec.fps = kFps;
  spec.frames = frames;
  spec.seed = random.raw();  // one phrase seed for the group: unison, or canon when offset
  std::vector<torch::Tensor> poses, trans;
  for (int d = 0; d < dancers; ++d) {
    spec.phrase_offset_beats = static_cast<double>(d * group.canon_beats);
    const auto one = choreograph_dancer(spec, path_of(plan.paths, d), torch::zeros({frames}, torch::kFloat64));
    poses.push_back(one.poses);
    trans.push_back(one.trans);
  }
  group.zup = {torch::stack(poses), torch::stack(trans)};
  return group;
}

void write_motion(const fs::path& path, const motion::SmplMotion& zup, int64_t frames) {
  const motion::SmplMotion yup = motion::zup_to_yup(zup);
  const int64_t dancers = yup.poses.size(0);
  data::PickleItems meta = {{data::PickleValue::str("orig_start"), data::PickleValue::integer(0)},
                            {data::PickleValue::str("orig_end"), data::PickleValue::integer(frames)}};
  data::PickleItems items = {
      {data::PickleValue::str("smpl_poses"), data::float32_array(yup.poses.reshape({dancers, frames, 72}))},
      {data::PickleValue::str("root_trans"), data::float32_array(yup.trans)},
      {data::PickleValue::str("smpl_betas"), data::float32_array(torch::zeros({dancers, 10}))},
      {data::PickleValue::str("meta"), data::PickleValue::dict(meta)}};
  data::write_pickle(path.string(), data::PickleValue::dict(items));
}

json annotations(const Song& song, const GroupPlan& plan, const GroupMotion& group, int dancers, int64_t frames) {
  json sections = json::array();
  for (size_t k = 0; k < song.sections.size(); ++k) {
    const auto& s = song.sections[k];
    const auto& f = plan.sections[k];
    sections.push_back({{"start", s.start},
                        {"end", s.end},
                        {"first_bar", s.first_bar},
                        {"label", s.label},
                        {"formation", f.preset},
                        {"spacing", f.spacing},
                        {"centre", {f.centre.x, f.centre.y}}});
  }
  json swaps = json::array();
  for (const auto& swap : plan.swaps) swaps.push_back({{"dancers", {swap.a, swap.b}}, {"start", swap.start}, {"end", swap.end}});
  return {{"style", style_name(song.spec.style)},
          {"bpm", song.spec.bpm},
          {"fps", kFps},
          {"frames", frames},
          {"dancers", dancers},
          {"up", "y"},
          {"beat_times", song.beat_times},
          {"downbeat_times", song.downbeat_times},
          {"sections", sections},
          {"swaps", swaps},
          {"group_mode", group.canon ? "canon" : "unison"},
          {"canon_offset_beats", group.canon_beats}};
}

void write_sequence(const fs::path& dir, const SynthOptions& options, int index) {
  Rng random(mix_seed(options.seed, static_cast<uint64_t>(index)));
  const int dancers = options.dancer_counts[static_cast<size_t>(index) % options.dancer_counts.size()];
  SongSpec spec = random_song_spec(random.raw(), options.seconds);
  spec.sample_rate = options.sample_rate;
  const Song song = synthesize_song(spec);
  const auto frames = static_cast<int64_t>(std::floor(options.seconds * kFps));
  const GroupPlan plan = group_plan(song, dancers, frames, options.min_distance, random);
  const GroupMotion group = dance(song, plan, dancers, frames, random);

  const std::string name = synth_sequence_name(options.seed, index, frames);
  write_motion(dir / "motions_smpl" / (name + ".pkl"), group.zup, frames);
  audio::write_wav_pcm16((dir / "musics" / (name + ".wav")).string(), song.samples, song.sample_rate);
  const json notes = annotations(song, plan, group, dancers, frames);
  write_file_atomically((dir / "annotations" / (name + ".json")).string(),
                        [&](std::ostream& out) { out << notes.dump(1) << "\n"; });
}

void check_options(const SynthOptions& o) {
  if (o.sequences < 1) throw Error("--sequences must be at least 1");
  if (o.dancer_counts.empty()) throw Error("--dancers needs at least one dancer count");
  for (const int count : o.dancer_counts) {
    if (count < 1 || count > 10) throw Error("dancer counts must be between 1 and 10, got " + std::to_string(count));
  }
  if (!(o.seconds >= 5 && o.seconds <= 600)) throw Error("--seconds must be between 5 and 600");
  if (!(o.min_distance > 0)) throw Error("the minimum distance must be positive");
}

json marker(const SynthOptions& o) {
  return {{"generator", "troupe synth"},
          {"sequences", o.sequences},
          {"dancer_counts", o.dancer_counts},
          {"seconds", o.seconds},
          {"seed", o.seed},
          {"sample_rate", o.sample_rate},
          {"min_distance", o.min_distance}};
}

void write_splits(const fs::path& dir, const SynthOptions& options, int64_t frames) {
  for (const char* split : {"train", "val", "test"}) {
    std::ostringstream names;
    for (int i = 0; i < options.sequences; ++i) {
      if (synth_split(i) == split) names << synth_sequence_name(options.seed, i, frames) << "\n";
    }
    write_file_atomically((dir / (std::string(split) + "_split_sequence_names.txt")).string(),
                          [&](std::ostream& out) { out << names.str(); });
  }
}

}  // namespace

std::string synth_sequence_name(uint64_t seed, int index, int64_t frames) {
  char name[96];
  std::snprintf(name, sizeof name, "synth-s%llu-%05d_00_0_%lld", static_cast<unsigned long long>(seed), index,
                static_cast<long long>(frames));
  return name;
}

std::string synth_split(int index) {
  if (index % 10 == 1) return "val";
  if (index % 10 == 2) return "test";
  return "train";
}

void write_synth_dataset(const std::string& out_dir, const SynthOptions& options) {
  check_options(options);
  if (fs::exists(out_dir) && !fs::exists(fs::path(out_dir) / kSynthMarkerFile)) {
    fail_file(out_dir, "exists and is not a Troupe-Synth dataset; refusing to replace it");
  }
  const fs::path building = out_dir + ".partial";
  fs::remove_all(building);
  for (const char* sub : {"motions_smpl", "musics", "annotations"}) fs::create_directories(building / sub);

  const int torch_threads = torch::get_num_threads();
  torch::set_num_threads(1);  // the workers share the cores; see data/prepare.cpp
  try {
    parallel_for_each(
        static_cast<size_t>(options.sequences), options.threads,
        [&](size_t i) { write_sequence(building, options, static_cast<int>(i)); }, options.progress);
  } catch (...) {
    torch::set_num_threads(torch_threads);
    fs::remove_all(building);
    throw;
  }
  torch::set_num_threads(torch_threads);
  write_splits(building, options, static_cast<int64_t>(std::floor(options.seconds * kFps)));
  write_file_atomically((building / kSynthMarkerFile).string(),
                        [&](std::ostream& out) { out << marker(options).dump(1) << "\n"; });
  fs::remove_all(out_dir);
  fs::rename(building, out_dir);
}

}  // namespace troupe::synth
