#include "synth/choreography.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>

#include "core/error.h"
#include "motion/contacts.h"
#include "motion/rotations.h"
#include "motion/skeleton.h"
#include "synth/joint_limits.h"

// Every check measures the output: joint positions come from FK of the returned poses, contacts from
// motion::foot_contacts, the same rules the dataset and the model use.
namespace troupe::synth {
namespace {

constexpr double kFps = 30;
constexpr double kBpm = 120;  // 15 frames a beat
constexpr double kFirstBeat = 0.5;
constexpr int kAnkles[2] = {7, 8};

std::vector<double> beat_times(double seconds) {
  std::vector<double> beats;
  for (double t = kFirstBeat; t < seconds + 2; t += 60 / kBpm) beats.push_back(t);
  return beats;
}

// A floor path as a function of time: (x, y) in metres, Z-up.
using PathFunction = std::function<std::array<double, 2>(double)>;

struct Clip {
  ChoreographySpec spec;
  torch::Tensor path, facing;
  motion::SmplMotion motion;
  torch::Tensor joints;    // (T, 24, 3) Z-up FK positions
  torch::Tensor contacts;  // (T, 4) for joints 7, 8, 10, 11
};

Clip dance(Style style, double seconds, const PathFunction& path_at, uint64_t seed = 7, double offset = 0) {
  Clip clip;
  clip.spec.style = style;
  clip.spec.beat_times = beat_times(seconds);
  clip.spec.frames = static_cast<int64_t>(seconds * kFps);
  clip.spec.seed = seed;
  clip.spec.phrase_offset_beats = offset;
  clip.path = torch::zeros({clip.spec.frames, 2}, torch::kFloat64);
  for (int64_t t = 0; t < clip.spec.frames; ++t) {
    const auto p = path_at(static_cast<double>(t) / kFps);
    clip.path[t][0] = p[0];
    clip.path[t][1] = p[1];
  }
  clip.facing = torch::zeros({clip.spec.frames}, torch::kFloat64);
  clip.motion = choreograph_dancer(clip.spec, clip.path, clip.facing);
  clip.joints = motion::forward_kinematics_axis_angle(motion::smpl_skeleton(), clip.motion.poses, clip.motion.trans);
  clip.contacts = motion::foot_contacts(clip.joints);
  return clip;
}

std::array<double, 2> standing(double) { return {0.3, -0.2}; }
std::array<double, 2> walking_1ms(double t) { return {-6 + 1.0 * t, 0.5}; }
// Stand, walk 3 m at 1 m/s, stand, curve back, stand: what the planner's transitions look like.
std::array<double, 2> mixed(double t) {
  const double u = std::fmod(t, 15.0);
  if (u < 4) return {0, 0};
  if (u < 7) return {u - 4, 0};
  if (u < 10) return {3, 0};
  const double a = std::min((u - 10) / 3, 1.0) * M_PI;
  return {1.5 + 1.5 * std::cos(a), -1.5 * std::sin(a) * 0.5};
}

// Runs of contact frames [first, last] of one foot joint (column of Clip::contacts).
std::vector<std::pair<int64_t, int64_t>> contact_runs(const Clip& clip, int column) {
  std::vector<std::pair<int64_t, int64_t>> runs;
  const auto c = clip.contacts.select(1, column);
  const int64_t n = c.size(0);
  for (int64_t t = 0; t < n; ++t) {
    if (c[t].item<double>() < 0.5) continue;
    const int64_t first = t;
    while (t + 1 < n && c[t + 1].item<double>() > 0.5) ++t;
    runs.emplace_back(first, t);
  }
  return runs;
}

// The largest distance any planted ankle drifts from where its contact run began.
double worst_skate(const Clip& clip) {
  double worst = 0;
  for (int foot = 0; foot < 2; ++foot)
    for (const auto& [first, last] : contact_runs(clip, foot)) {
      const auto ankle = clip.joints.select(1, kAnkles[foot]).slice(0, first, last + 1);
      worst = std::max(worst, (ankle - ankle[0]).norm(2, -1).max().item<double>());
    }
  return worst;
}

// The largest minus smallest unwrapped heading of the pelvis' forward axis, radians. SMPL's forward +z
// is the third column of the global orientation; at yaw 0 it is -y in the Z-up output.
double pelvis_heading_range(const Clip& clip) {
  const auto R = motion::axis_angle_to_matrix(clip.motion.poses.select(1, 0));
  const auto forward = R.select(-1, 2);
  const auto heading = torch::atan2(forward.select(-1, 0), -forward.select(-1, 1));
  double unwrapped = heading[0].item<double>(), lo = unwrapped, hi = unwrapped;
  for (int64_t t = 1; t < heading.size(0); ++t) {
    unwrapped += std::remainder(heading[t].item<double>() - heading[t - 1].item<double>(), 2 * M_PI);
    lo = std::min(lo, unwrapped);
    hi = std::max(hi, unwrapped);
  }
  return hi - lo;
}

TEST(Choreography, OutputIsZupSmplMotionFacingTheAudience) {
  const auto clip = dance(Style::kPop, 4, standing);
  ASSERT_EQ(clip.motion.poses.sizes(), (std::vector<int64_t>{120, 24, 3}));
  ASSERT_EQ(clip.motion.trans.sizes(), (std::vector<int64_t>{120, 3}));
  EXPECT_EQ(clip.motion.poses.scalar_type(), torch::kFloat64);
  // Z-up: the head is well above the feet; the toes point to -y (the audience) at zero yaw.
  const auto j = clip.joints.mean(0);
  EXPECT_GT(j[15][2].item<double>() - j[10][2].item<double>(), 1.2);
  EXPECT_LT(j[10][1].item<double>() - j[7][1].item<double>(), -0.08);
  EXPECT_LT(j[11][1].item<double>() - j[8][1].item<double>(), -0.08);
  // The left hip is on the dancer's left: facing -y with z up, that is +x.
  EXPECT_GT(j[1][0].item<double>(), j[2][0].item<double>());
}

TEST(Choreography, PlantedFeetAreOnTheFloorAndAFootIsNearlyAlwaysDown) {
  for (const auto style : kAllStyles) {
    const auto clip = dance(style, 16, mixed);
    for (int column = 0; column < 4; ++column) {
      const auto height = clip.joints.select(1, motion::kFootJoints[column]).select(1, 2);
      const double floor = height.min().item<double>();
      // The official rule counts the last frame as still whatever the foot does: leave it out.
      auto in_contact = clip.contacts.select(1, column) > 0.5;
      in_contact[-1] = false;
      const double highest = height.masked_select(in_contact).max().item<double>();
      EXPECT_LT(highest - floor, 0.02) << style_name(style) << " joint " << motion::kFootJoints[column];
    }
    const double some_foot_down = (clip.contacts.amax(1) > 0.5).to(torch::kFloat64).mean().item<double>();
    EXPECT_GE(some_foot_down, 0.9) << style_name(style);
  }
}

TEST(Choreography, PlantedAnklesDoNotSkateWhileThePathMoves) {
  for (const auto style : kAllStyles) {
    const auto clip = dance(style, 12, walking_1ms);
    EXPECT_LT(worst_skate(clip), 0.01) << style_name(style);
  }
}

TEST(Choreography, PlantedAnklesDoNotSkateDuringTurns) {
  // Find seeds whose phrases include a 360-degree turn, from the output's pelvis heading alone.
  int turning = 0;
  for (uint64_t seed = 1; seed <= 12 && turning < 3; ++seed)
    for (const auto style : {Style::kPop, Style::kLatin, Style::kElectro}) {
      const auto clip = dance(style, 20, seed % 2 ? standing : walking_1ms, seed);
      if (pelvis_heading_range(clip) < 1.8 * M_PI) continue;
      ++turning;
      EXPECT_LT(worst_skate(clip), 0.01) << style_name(style) << " seed " << seed;
    }
  EXPECT_GE(turning, 3);
}

TEST(Choreography, TouchDownsLandOnBeatsOrHalfBeats) {
  for (const auto style : kAllStyles) {
    const auto clip = dance(style, 16, mixed);
    int steps = 0, on_grid = 0;
    for (int foot = 0; foot < 2; ++foot)
      for (const auto& [first, last] : contact_runs(clip, foot)) {
        if (first == 0 || last == clip.spec.frames - 1) continue;  // runs cut by the clip's ends
        ++steps;
        // Distance in frames to the nearest half beat.
        const double half_beats = (static_cast<double>(first) / kFps - kFirstBeat) * kBpm / 30;
        const double frames_off = std::abs(half_beats - std::round(half_beats)) * 30 / kBpm * kFps;
        on_grid += frames_off <= 2;
      }
    EXPECT_GT(steps, 16) << style_name(style);
    EXPECT_GE(on_grid, 0.9 * steps) << style_name(style) << ": " << on_grid << " of " << steps;
  }
}

TEST(Choreography, EveryStyleStaysWithinJointLimitsAndFollowsThePath) {
  for (const auto style : kAllStyles) {
    const auto clip = dance(style, 30, mixed, 11 + static_cast<uint64_t>(style));
    ASSERT_FALSE(clip.motion.poses.isnan().any().item<bool>()) << style_name(style);
    ASSERT_FALSE(clip.motion.trans.isnan().any().item<bool>()) << style_name(style);
    const auto report = check_joint_limits(clip.motion.poses);
    EXPECT_TRUE(report.ok()) << style_name(style) << ": " << report.summary();
    const double off_path = (clip.motion.trans.slice(1, 0, 2) - clip.path).norm(2, -1).max().item<double>();
    EXPECT_LT(off_path, 0.10) << style_name(style);
  }
}

TEST(Choreography, FastPathStretchesTheStrideWithoutSkating) {
  // Stride: the mean distance between one ankle's successive footprints.
  const auto stride = [](const Clip& clip) {
    double total = 0;
    int count = 0;
    const auto runs = contact_runs(clip, 0);
    for (size_t i = 1; i < runs.size(); ++i) {
      const auto a = clip.joints[runs[i - 1].first][7], b = clip.joints[runs[i].first][7];
      total += (a - b).slice(0, 0, 2).norm().item<double>();
      ++count;
    }
    return total / std::max(count, 1);
  };
  const auto slow = dance(Style::kPop, 10, [](double t) { return std::array<double, 2>{-3 + 0.5 * t, 0}; });
  const auto fast = dance(Style::kPop, 10, [](double t) { return std::array<double, 2>{-10 + 2.0 * t, 0}; });
  EXPECT_GT(stride(fast), 1.5 * stride(slow));
  EXPECT_LT(worst_skate(fast), 0.01);
  EXPECT_LT((fast.motion.trans.slice(1, 0, 2) - fast.path).norm(2, -1).max().item<double>(), 0.10);
  EXPECT_TRUE(check_joint_limits(fast.motion.poses).ok()) << check_joint_limits(fast.motion.poses).summary();
}

TEST(Choreography, SameSeedSameMotionOtherSeedOtherPhrases) {
  const auto a = dance(Style::kFunk, 12, mixed, 3), b = dance(Style::kFunk, 12, mixed, 3);
  EXPECT_TRUE(torch::equal(a.motion.poses, b.motion.poses));
  EXPECT_TRUE(torch::equal(a.motion.trans, b.motion.trans));
  const auto c = dance(Style::kFunk, 12, mixed, 4);
  EXPECT_GT((a.motion.poses - c.motion.poses).abs().max().item<double>(), 0.3);
}

TEST(Choreography, CanonIsTheUnisonDelayedByTheOffset) {
  const double offset_beats = 2;
  const int64_t shift = static_cast<int64_t>(offset_beats * 60 / kBpm * kFps);  // 30 frames
  const auto unison = dance(Style::kHipHop, 16, standing, 5);
  const auto canon = dance(Style::kHipHop, 16, standing, 5, offset_beats);
  // Away from the clip's edges (two bars each side), frame t + shift of the canon is frame t of the unison.
  const int64_t begin = 60, end = unison.spec.frames - 60 - shift;
  const auto local = [](const Clip& c, int64_t from, int64_t to) {
    return motion::axis_angle_to_matrix(c.motion.poses.slice(0, from, to));
  };
  const double err = (local(canon, begin + shift, end + shift) - local(unison, begin, end)).abs().max().item<double>();
  EXPECT_LT(err, 1e-9);
  EXPECT_LT((canon.joints.slice(0, begin + shift, end + shift) - unison.joints.slice(0, begin, end))
                .abs().max().item<double>(), 1e-9);
  // ... and it is not simply the same motion.
  EXPECT_GT((local(canon, begin, end) - local(unison, begin, end)).abs().max().item<double>(), 0.1);
}

TEST(Choreography, StylesMoveDifferently) {
  struct Features {
    double wrist_speed, steps_per_second, bounce;
  };
  std::map<Style, Features> features;
  for (const auto style : kAllStyles) {
    const auto clip = dance(style, 16, standing, 9);
    const auto wrists = clip.joints.index_select(1, torch::tensor({20, 21}));
    const double wrist_speed = torch::diff(wrists, 1, 0).norm(2, -1).mean().item<double>() * kFps;
    const double steps = static_cast<double>(contact_runs(clip, 0).size() + contact_runs(clip, 1).size());
    const auto height = clip.motion.trans.select(1, 2);
    features[style] = {wrist_speed, steps / 16, (height.max() - height.min()).item<double>()};
  }
  const auto differ = [](double a, double b) { return std::abs(a - b) > 0.15 * std::max(a, b); };
  for (const auto a : kAllStyles)
    for (const auto b : kAllStyles) {
      if (a >= b) continue;
      const auto& fa = features[a];
      const auto& fb = features[b];
      EXPECT_TRUE(differ(fa.wrist_speed, fb.wrist_speed) || differ(fa.steps_per_second, fb.steps_per_second) ||
                  differ(fa.bounce, fb.bounce))
          << style_name(a) << " vs " << style_name(b);
    }
}

TEST(Choreography, RejectsBadInput) {
  ChoreographySpec spec;
  spec.beat_times = beat_times(2);
  spec.frames = 60;
  const auto path = torch::zeros({60, 2}, torch::kFloat64), facing = torch::zeros({60}, torch::kFloat64);
  EXPECT_NO_THROW(choreograph_dancer(spec, path, facing));
  EXPECT_THROW(choreograph_dancer(spec, torch::zeros({59, 2}, torch::kFloat64), facing), Error);
  EXPECT_THROW(choreograph_dancer(spec, path, torch::zeros({60, 1}, torch::kFloat64)), Error);
  spec.beat_times = {1.0, 0.5};
  EXPECT_THROW(choreograph_dancer(spec, path, facing), Error);
}

}  // namespace
}  // namespace troupe::synth
