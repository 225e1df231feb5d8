// The whole-song pipeline with the bundled model, on a short Troupe-Synth song: shapes and sync,
// roots on the planned path, spacing, seams between windows, determinism, bad requests.
#include "common/error_of.h"
#include "generate/pipeline.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "export/motion_file.h"
#include "generate/output.h"
#include "generate/report.h"
#include "motion/contacts.h"
#include "synth/music.h"

namespace troupe::generate {
namespace {

namespace fs = std::filesystem;

constexpr double kSongSeconds = 10;

struct TestSong {
  audio::Audio audio;
  control::BeatGrid grid;
};

const TestSong& song() {
  static const TestSong s = [] {
    synth::SongSpec spec;
    spec.bpm = 120;
    spec.seconds = kSongSeconds;
    spec.seed = 3;
    spec.sample_rate = 22050;
    const synth::Song made = synth::synthesize_song(spec);
    return TestSong{{made.samples, made.sample_rate}, {made.beat_times, 4, kSongSeconds}};
  }();
  return s;
}

Models& models() {
  static Models m = [] {
    torch::set_num_threads(1);
    return load_models(default_model_dir());
  }();
  return m;
}

constexpr const char* kPlan = R"({"spacing": 1.2, "keyframes": [{"time": 0, "formation": "line"},
  {"bar": 2, "formation": "v"}], "swaps": [{"dancers": [0, 2], "start": 6.0, "end": 8.5}]})";

GenerateOptions planned(int64_t dancers, uint64_t seed) {
  GenerateOptions options;
  options.dancers = dancers;
  options.seed = seed;
  options.sampling_steps = 6;
  options.plan = control::parse_plan(kPlan, "test plan", static_cast<int>(dancers), song().grid);
  return options;
}

const Dance& planned_dance() {
  static const Dance dance = generate_dance(song().audio, "test song", models(), planned(3, 1));
  return dance;
}

TEST(Generate, OutputCoversTheSongFrameForFrame) {
  const Dance& dance = planned_dance();
  const int64_t frames = static_cast<int64_t>(kSongSeconds * kFps);  // the song is exactly 10 s
  EXPECT_EQ(dance.poses.sizes(), (std::vector<int64_t>{3, frames, 24, 3}));
  EXPECT_EQ(dance.trans.sizes(), (std::vector<int64_t>{3, frames, 3}));
  EXPECT_EQ(dance.joints.sizes(), (std::vector<int64_t>{3, frames, 24, 3}));
  EXPECT_EQ(dance.contacts.sizes(), (std::vector<int64_t>{3, frames, 4}));
  EXPECT_TRUE(torch::isfinite(dance.joints).all().item<bool>());
  EXPECT_EQ(dance.trajectory_source, "plan");
}

TEST(Generate, RootsFollowThePlannedPathExactlyAndKeepTheirDistance) {
  const Dance& dance = planned_dance();
  const auto plan = planned(3, 1).plan;
  const control::Trajectories paths = control::plan_paths(plan->keyframes, plan->swaps, 300, plan->options);
  for (int d = 0; d < 3; ++d) {
    for (int t = 0; t < 300; t += 7) {
      EXPECT_DOUBLE_EQ(dance.trans[d][t][0].item<double>(), paths.at(d, t).x) << d << " " << t;
      EXPECT_DOUBLE_EQ(dance.trans[d][t][1].item<double>(), paths.at(d, t).y) << d << " " << t;
    }
  }
  const auto xy = dance.trans.narrow(-1, 0, 2);
  for (int a = 0; a < 3; ++a) {
    for (int b = a + 1; b < 3; ++b) EXPECT_GE((xy[a] - xy[b]).norm(2, -1).min().item<double>(), 0.5);
  }
}

// Windows start every L - overlap frames; the frame after each window's inpainted prefix is
// where a seam would show.
TEST(Generate, WindowsJoinWithoutAJumpLargerThanAnyInsideAWindow) {
  const Dance& dance = planned_dance();
  const int64_t window = models().motion.data.window, overlap = GenerateOptions{}.overlap_frames;
  const int64_t stride = window - overlap;
  const auto step = (dance.joints.narrow(1, 1, 299) - dance.joints.narrow(1, 0, 299)).norm(2, -1).amax({0, 2});  // (299,)
  auto at_seam = torch::zeros({299}, torch::kBool);
  for (int64_t start = stride; start + window <= 300; start += stride) at_seam[start + overlap - 1] = true;
  at_seam[300 - window + overlap - 1] = true;  // the last window ends with the song
  const double inside = step.masked_select(~at_seam).max().item<double>();
  EXPECT_LE(step.masked_select(at_seam).max().item<double>(), inside);
}

TEST(Generate, FootLockingSlowsThePlantedFeetAndChangesOnlyTheLegs) {
  GenerateOptions raw_options = planned(3, 1);
  raw_options.foot_lock = false;
  const Dance raw = generate_dance(song().audio, "test song", models(), raw_options);
  const Dance& locked = planned_dance();
  EXPECT_TRUE(locked.feet_locked);
  EXPECT_FALSE(raw.feet_locked);
  EXPECT_TRUE(torch::equal(raw.trans, locked.trans));
  EXPECT_TRUE(torch::equal(raw.contacts, locked.contacts));
  const auto leg_joints = torch::tensor({1, 2, 4, 5, 7, 8});
  auto others = torch::ones({24}, torch::kBool);
  others.index_put_({leg_joints}, false);
  EXPECT_TRUE(torch::equal(raw.poses.index({torch::indexing::Slice(), torch::indexing::Slice(), others}),
                           locked.poses.index({torch::indexing::Slice(), torch::indexing::Slice(), others})));
  EXPECT_FALSE(torch::equal(raw.poses, locked.poses));
  const auto skate = [](const Dance& d) {
    return motion::planted_foot_speeds(d.joints, d.contacts, kFps).mean().item<double>();
  };
  EXPECT_LT(skate(locked), 0.8 * skate(raw));
  EXPECT_EQ(dance_report(raw, ReportContext{})["foot_lock"], false);
  EXPECT_EQ(dance_report(locked, ReportContext{})["foot_lock"], true);
}

TEST(Generate, TheSameSeedGivesTheSameDanceAndAnotherSeedAnother) {
  const Dance again = generate_dance(song().audio, "test song", models(), planned(3, 1));
  EXPECT_TRUE(torch::equal(again.poses, planned_dance().poses));
  const Dance other = generate_dance(song().audio, "test song", models(), planned(3, 2));
  EXPECT_FALSE(torch::allclose(other.poses, planned_dance().poses));
}

// bf16 follows the same path exactly and stays close to the fp32 dance of the same seed: with
// the bundled model, 0.0021 m mean joint distance against 0.050 m for another seed's fp32 dance
// (docs/tcdiff_bf16.md, "Closeness to fp32").
TEST(Generate, Bf16DancesCloseToTheFp32DanceOfItsSeed) {
  GenerateOptions options = planned(3, 1);
  options.precision = diffusion::Precision::kBf16;
  const Dance fast = generate_dance(song().audio, "test song", models(), options);
  const Dance& reference = planned_dance();
  EXPECT_TRUE(torch::equal(fast.trans.narrow(-1, 0, 2), reference.trans.narrow(-1, 0, 2)));
  const Dance other_seed = generate_dance(song().audio, "test song", models(), planned(3, 2));
  const auto distance = [&](const Dance& dance) {
    return (dance.joints - reference.joints).norm(2, -1).mean().item<double>();
  };
  std::printf("mean joint distance to the fp32 dance: bf16 %.4f m, another seed %.4f m\n", distance(fast),
              distance(other_seed));
  EXPECT_GT(distance(fast), 0.0) << "the dance must really be sampled in bf16";
  EXPECT_LT(distance(fast), 0.1 * distance(other_seed));
}

TEST(Generate, WithoutAPlanTheNavigatorWritesTheTrajectories) {
  GenerateOptions options;
  options.dancers = 4;
  options.sampling_steps = 4;
  const Dance dance = generate_dance(song().audio, "test song", models(), options);
  EXPECT_EQ(dance.trajectory_source, "dbn");
  EXPECT_EQ(dance.requested.sizes(), (std::vector<int64_t>{4, 300, 2}));
  EXPECT_TRUE(torch::isfinite(dance.requested).all().item<bool>());
  EXPECT_TRUE(torch::equal(dance.trans.narrow(-1, 0, 2), dance.requested));
}

// The navigator's paths keep to the floor limits, which the bundled DBN's raw roll-out does not.
TEST(Generate, NavigatorTrajectoriesKeepToTheFloorLimits) {
  GenerateOptions options;
  options.dancers = 5;
  const auto floor = floor_trajectories(song().audio, "test song", models(), options);  // (5, 300, 2)
  const auto speed = (floor.narrow(1, 1, 299) - floor.narrow(1, 0, 299)).norm(2, -1) * kFps;
  const double float32_slack = 1e-4;  // the models' dtype
  EXPECT_LE(speed.max().item<double>(), options.floor_limits.max_speed + float32_slack);
  const auto xy = floor.unsqueeze(1) - floor.unsqueeze(0);
  const auto apart = xy.norm(2, -1) + torch::eye(5, floor.options()).unsqueeze(-1) * 1e3;
  EXPECT_GE(apart.min().item<double>(), options.floor_limits.min_distance - float32_slack);
}

// While rolling out, the DBN keeps pairs rollout_margin beyond the minimum, so that after
// smoothing few frames are pressed against the minimum by the last pass.
TEST(Generate, TheRollOutMarginKeepsPairsOffTheMinimumDistance) {
  // Music unlike Troupe-Synth's (white noise) draws the bundled DBN's dancers together, as real
  // songs do.
  torch::manual_seed(4);
  const auto noise = (torch::rand({22050 * 10}) * 0.6 - 0.3).contiguous();
  const audio::Audio song{std::vector<float>(noise.data_ptr<float>(), noise.data_ptr<float>() + noise.numel()), 22050};
  const auto pressed_fraction = [&song](double margin) {
    GenerateOptions options;
    options.dancers = 6;
    options.floor_limits.rollout_margin = margin;
    const auto floor = floor_trajectories(song, "noise", models(), options);  // (6, 300, 2)
    const auto apart = (floor.unsqueeze(1) - floor.unsqueeze(0)).norm(2, -1) + torch::eye(6, floor.options()).unsqueeze(-1) * 1e3;
    const auto closest = std::get<0>(apart.flatten(0, 1).min(0));  // (300,)
    return (closest < options.floor_limits.min_distance + 0.02).to(torch::kFloat64).mean().item<double>();
  };
  const double without = pressed_fraction(0.0), with = pressed_fraction(dbn::FloorLimits{}.rollout_margin);
  std::printf("frames with a pair within 2 cm of the minimum: %.3f without the margin, %.3f with\n", without, with);
  EXPECT_GT(without, 0.2);
  EXPECT_LT(with, 0.5 * without);
}

using testing::error_of;

TEST(Generate, RequestsTheModelCannotServeAreRefused) {
  GenerateOptions options;
  options.dancers = models().max_dancers() + 1;
  EXPECT_NE(error_of([&] { generate_dance(song().audio, "s", models(), options); }).find("dancers, not"),
            std::string::npos);
  audio::Audio short_song = song().audio;
  short_song.samples.resize(static_cast<size_t>(short_song.sample_rate));  // 1 s
  options.dancers = 2;
  EXPECT_NE(error_of([&] { generate_dance(short_song, "short.wav", models(), options); })
                .find("short.wav: the song lasts 1 s, shorter than one"),
            std::string::npos);
  EXPECT_NE(error_of([&] { control::parse_plan(kPlan, "plan.json", 2, song().grid); }).find("plan.json"),
            std::string::npos);  // the swap names dancer 2 of 2
  options.overlap_frames = models().motion.data.window;
  EXPECT_NE(error_of([&] { generate_dance(song().audio, "s", models(), options); }).find("window overlap of"),
            std::string::npos);
}

// The bundled navigator with an untrained paper-fusion denoiser for 3 dancers whose record says
// it was trained padded to `pad_to` (0: not padded): enough for shapes, masks and errors. A
// one-stage one is the Table 3 baseline that denoises the floor path too.
Models fixed_count_models(int64_t pad_to, bool one_stage = false) {
  Models m = models();  // a copy; only its denoiser is replaced
  auto config = tcdiff::tcdiff_preset("tiny");
  config.fusion = tcdiff::FusionMode::kPaper;
  config.dancers = 3;
  config.one_stage_baseline = one_stage;
  config.window = m.motion.data.window;
  torch::manual_seed(0);
  m.motion.model = tcdiff::Denoiser(config);
  m.motion.model->eval();
  m.motion.data.pad_to = pad_to;
  m.id = "fixed-3";
  return m;
}

TEST(Generate, AModelTrainedPaddedToThreeDancesFewerAndRefusesMore) {
  Models padded = fixed_count_models(3);
  EXPECT_EQ(padded.min_dancers(), 1);
  EXPECT_EQ(padded.max_dancers(), 3);
  GenerateOptions options;
  options.dancers = 2;
  options.sampling_steps = 2;
  const Dance dance = generate_dance(song().audio, "test song", padded, options);  // DBN paths, padded motion
  const int64_t frames = static_cast<int64_t>(kSongSeconds * kFps);
  EXPECT_EQ(dance.poses.sizes(), (std::vector<int64_t>{2, frames, 24, 3}));
  EXPECT_EQ(dance.requested.sizes(), (std::vector<int64_t>{2, frames, 2}));
  EXPECT_TRUE(torch::isfinite(dance.joints).all().item<bool>());
  EXPECT_TRUE(torch::isfinite(dance.poses).all().item<bool>());
  EXPECT_TRUE(torch::equal(dance.trans.narrow(-1, 0, 2), dance.requested));

  options.dancers = 4;
  const std::string more = error_of([&] { generate_dance(song().audio, "s", padded, options); });
  EXPECT_NE(more.find("model fixed-3 serves 1 to 3 dancers, not 4 (its motion model was trained padded to 3)"),
            std::string::npos)
      << more;
  options.dancers = 2;  // a fixed-count model trained without padding serves its count only
  Models unpadded = fixed_count_models(0);
  const std::string fewer = error_of([&] { floor_trajectories(song().audio, "s", unpadded, options); });
  EXPECT_NE(fewer.find("serves 3 to 3 dancers, not 2"), std::string::npos) << fewer;
}

TEST(Generate, AOneStageBaselineDancesItsOwnFloorPathNotTheNavigators) {
  GenerateOptions options;
  options.dancers = 3;
  options.sampling_steps = 2;
  Models one_stage = fixed_count_models(0, true);
  const Dance own = generate_dance(song().audio, "test song", one_stage, options);
  EXPECT_TRUE(torch::isfinite(own.trans).all().item<bool>());
  EXPECT_GT((own.trans.narrow(-1, 0, 2) - own.requested).abs().max().item<double>(), 0.1);
  Models two_stage = fixed_count_models(0);
  const Dance guided = generate_dance(song().audio, "test song", two_stage, options);
  EXPECT_TRUE(torch::equal(guided.trans.narrow(-1, 0, 2), guided.requested));
}

TEST(Output, WritesEveryFileAtomicallyAndRefusesForeignFolders) {
  const std::string dir = (fs::temp_directory_path() / ("troupe_generate_out_" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  const Dance& dance = planned_dance();
  ReportContext context{models().id, "test song", 1, 0.5, {15, 30, 45}, {}};
  write_output(dir, dance, song().audio, dance_report(dance, context), 0.5, false);
  for (const char* file : {"motion.npz", "music.wav", "trajectories.json", "report.json", "viewer.html",
                           "exports/dance.glb", "exports/dance_dancer0.bvh"}) {
    EXPECT_TRUE(fs::exists(fs::path(dir) / file)) << file;
  }
  const exporting::GroupMotion back = exporting::read_group_motion((fs::path(dir) / "motion.npz").string());
  EXPECT_EQ(back.dancers(), 3);
  EXPECT_EQ(back.frames(), 300);
  std::ifstream report_file(fs::path(dir) / "report.json");
  const auto report = nlohmann::json::parse(report_file);
  EXPECT_GE(report["group"]["min_root_distance_m"].get<double>(), 0.5);
  EXPECT_EQ(report["per_dancer"].size(), 3u);
  EXPECT_EQ(report["group"]["trajectory_error_max_m"].get<double>(), 0.0);

  write_output(dir, dance, song().audio, dance_report(dance, context), 0.5, false);  // an earlier output is replaced
  const std::string foreign = dir + "_foreign";
  fs::create_directories(foreign);
  std::ofstream(fs::path(foreign) / "notes.txt") << "mine";
  const std::string refused = error_of([&] { write_output(foreign, dance, song().audio, {}, 0.5, false); });
  EXPECT_NE(refused.find("not an earlier Troupe output"), std::string::npos) << refused;
  EXPECT_FALSE(fs::exists(foreign + ".partial"));
  fs::remove_all(dir);
  fs::remove_all(foreign);
}

}  // namespace
}  // namespace troupe::generate
