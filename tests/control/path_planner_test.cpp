#include "control/path_planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "control/assignment.h"
#include "core/error.h"
#include "measure.h"

namespace troupe::control {
namespace {

constexpr double kFps = 30;

int frame_of(double t) { return static_cast<int>(std::lround(t * kFps)); }

Formation shifted(Formation f, double dx, double dy) {
  for (Point& p : f) p = {p.x + dx, p.y + dy};
  return f;
}

Formation assigned(const Formation& from, const Formation& slots) {
  const std::vector<int> slot = assign_slots(from, slots);
  Formation out(slots.size());
  for (size_t d = 0; d < slot.size(); ++d) out[d] = slots[slot[d]];
  return out;
}

struct RandomPlan {
  std::vector<Keyframe> keys;
  std::vector<SwapEvent> swaps;
  int frames = 0;
};

// Random preset sequences on whole-frame times: transitions of 1.5-3 s and holds of 2.5-4 s, in half
// of which a dancer swaps with its nearest neighbour. `shuffle` hands out the slots at random
// instead of by assign_slots, which makes dancers cross and the planner detour.
RandomPlan random_plan(unsigned seed, int dancers, bool shuffle) {
  std::mt19937 rng(seed);
  auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  auto whole_frames = [&](double lo, double hi) { return std::round(uniform(lo, hi) * kFps) / kFps; };
  const std::vector<std::string>& names = preset_names();
  RandomPlan plan;
  double t = whole_frames(0, 1);
  Formation standing;
  for (int k = 0; k < 5; ++k) {
    Formation slots;
    do {  // a preset that fits on the stage with half a metre to spare
      slots = preset_formation(names[rng() % names.size()], dancers, uniform(1.0, 1.4));
      slots = shifted(slots, uniform(-1, 1), uniform(-0.5, 0.5));
    } while (
        std::any_of(slots.begin(), slots.end(), [](Point p) { return std::abs(p.x) > 5.5 || std::abs(p.y) > 3.5; }));
    if (shuffle) std::shuffle(slots.begin(), slots.end(), rng);
    Keyframe key{t, standing.empty() || shuffle ? slots : assigned(standing, slots), -1};
    if (k > 0) {
      // Long enough for the furthest traveller at 80 % of the top speed.
      double furthest = 0;
      for (int d = 0; d < dancers; ++d) furthest = std::max(furthest, distance(standing[d], key.positions[d]));
      key.transition = std::max(whole_frames(1.5, 3.0), std::ceil(1.875 * furthest / 2.0 * kFps) / kFps);
      key.time = t = t + key.transition;
    }
    plan.keys.push_back(key);
    standing = key.positions;
    const double hold = whole_frames(2.5, 4.0);
    if (rng() % 2 == 0) {
      const int a = static_cast<int>(rng() % dancers);
      int b = a == 0 ? 1 : 0;
      for (int d = 0; d < dancers; ++d) {
        if (d != a && distance(standing[a], standing[d]) < distance(standing[a], standing[b])) b = d;
      }
      plan.swaps.push_back({a, b, t + 0.2, t + hold - 0.2});
      std::swap(standing[a], standing[b]);
    }
    t += hold;
  }
  plan.frames = frame_of(t);
  return plan;
}

void expect_invariants(const RandomPlan& plan, const Trajectories& tr, const PlannerOptions& o) {
  const Closest closest = closest_pair(tr);
  EXPECT_GE(closest.distance, o.min_distance - 1e-9)
      << "dancers " << closest.a << " and " << closest.b << " at frame " << closest.frame;
  EXPECT_TRUE(on_stage(tr, o));
  EXPECT_LE(top_speed(tr, kFps), o.max_speed + 1e-9);
  for (const Keyframe& key : plan.keys) {
    const int f = frame_of(key.time);
    for (int d = 0; d < tr.dancers; ++d) {
      EXPECT_NEAR(tr.at(d, f).x, key.positions[d].x, 1e-9);
      EXPECT_NEAR(tr.at(d, f).y, key.positions[d].y, 1e-9);
      // Arriving at rest: the frames either side of the keyframe barely move.
      if (f > 0) {
        EXPECT_LT(distance(tr.at(d, f - 1), tr.at(d, f)) * kFps, 0.05);
      }
      if (f + 1 < tr.frames) {
        EXPECT_LT(distance(tr.at(d, f + 1), tr.at(d, f)) * kFps, 0.05);
      }
    }
  }
  EXPECT_LT(top_acceleration(tr, kFps), 30.0);  // no velocity jumps anywhere
}

TEST(PathPlanner, RandomPresetSequencesKeepEveryInvariant) {
  const PlannerOptions options;
  for (int dancers = 2; dancers <= 8; ++dancers) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
      SCOPED_TRACE("dancers=" + std::to_string(dancers) + " seed=" + std::to_string(seed));
      const RandomPlan plan = random_plan(seed * 101 + dancers, dancers, false);
      Trajectories tr;
      ASSERT_NO_THROW(tr = plan_paths(plan.keys, plan.swaps, plan.frames, options));
      ASSERT_EQ(tr.dancers, dancers);
      ASSERT_EQ(tr.frames, plan.frames);
      expect_invariants(plan, tr, options);
    }
  }
}

// Slots handed out at random make paths cross; the planner must detour or refuse, never collide.
TEST(PathPlanner, ShuffledSlotsAreDetouredAroundOrRefused) {
  const PlannerOptions options;
  int planned = 0, attempts = 0;
  for (int dancers = 2; dancers <= 8; ++dancers) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
      SCOPED_TRACE("dancers=" + std::to_string(dancers) + " seed=" + std::to_string(seed));
      const RandomPlan plan = random_plan(seed * 7919 + dancers, dancers, true);
      ++attempts;
      try {
        const Trajectories tr = plan_paths(plan.keys, plan.swaps, plan.frames, options);
        expect_invariants(plan, tr, options);
        ++planned;
      } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("keyframe"), std::string::npos) << e.what();
      }
    }
  }
  EXPECT_GE(planned, attempts * 3 / 4);
}

TEST(PathPlanner, HoldsBeforeTheFirstAndAfterTheLastKeyframe) {
  const Formation line = preset_formation("line", 3), v = preset_formation("v", 3);
  const Trajectories tr = plan_paths({{2, line}, {5, v}}, {}, frame_of(8), {});
  for (int d = 0; d < 3; ++d) {
    for (int t = 0; t <= frame_of(2); ++t) EXPECT_NEAR(distance(tr.at(d, t), line[d]), 0, 1e-12);
    for (int t = frame_of(5); t < tr.frames; ++t) EXPECT_NEAR(distance(tr.at(d, t), v[d]), 0, 1e-12);
  }
}

TEST(PathPlanner, TransitionsStartOnTimeAndStopSmoothlyOnTheKeyframe) {
  const Formation line = preset_formation("line", 4), circle = assigned(line, preset_formation("circle", 4, 1.5));
  const Trajectories tr = plan_paths({{0, line}, {6, circle, 2}}, {}, frame_of(8), {});
  for (int d = 0; d < 4; ++d) {
    // Still until 4 s, moving after it.
    EXPECT_NEAR(distance(tr.at(d, frame_of(4)), line[d]), 0, 1e-12);
    EXPECT_GT(distance(tr.at(d, frame_of(5)), line[d]), 0.1);
    // Velocity is near zero on both sides of the arrival.
    EXPECT_LT(distance(tr.at(d, frame_of(6) - 1), tr.at(d, frame_of(6))) * kFps, 0.01);
    EXPECT_LT(distance(tr.at(d, frame_of(4) + 1), tr.at(d, frame_of(4))) * kFps, 0.01);
  }
  // Velocity never jumps: the per-frame change of velocity stays that of a smooth ease.
  EXPECT_LT(top_acceleration(tr, kFps), 5.0);
}

double deviation_from_segment(const Trajectories& tr, int d, int from, int to) {
  const Point a = tr.at(d, from), b = tr.at(d, to);
  const double length = distance(a, b);
  double most = 0;
  for (int t = from; t <= to; ++t) {
    const Point p = tr.at(d, t);
    most = std::max(most, std::abs((b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x)) / length);
  }
  return most;
}

void expect_swapped(const Trajectories& tr, const SwapEvent& s, const PlannerOptions& o) {
  const int begin = frame_of(s.start), end = frame_of(s.end);
  EXPECT_NEAR(distance(tr.at(s.a, end), tr.at(s.b, begin)), 0, 1e-9);
  EXPECT_NEAR(distance(tr.at(s.b, end), tr.at(s.a, begin)), 0, 1e-9);
  // Passing each other on opposite sides, each bulges at least half the minimum distance.
  EXPECT_GE(deviation_from_segment(tr, s.a, begin, end), o.min_distance / 2 - 1e-9);
  EXPECT_GE(deviation_from_segment(tr, s.b, begin, end), o.min_distance / 2 - 1e-9);
  for (int d = 0; d < tr.dancers; ++d) {
    if (d == s.a || d == s.b) continue;
    for (int t = begin; t <= end; ++t) EXPECT_NEAR(distance(tr.at(d, t), tr.at(d, begin)), 0, 1e-12);
  }
  EXPECT_GE(closest_pair(tr).distance, o.min_distance - 1e-9);
  EXPECT_TRUE(on_stage(tr, o));
}

TEST(PathPlanner, SwapsExchangeOnCurvedPathsAroundTheOthers) {
  const PlannerOptions o;
  const Formation line = preset_formation("line", 4);
  for (const SwapEvent& s : {SwapEvent{0, 3, 1, 5}, SwapEvent{1, 2, 1, 2.5}, SwapEvent{2, 1, 0.5, 3.5}}) {
    SCOPED_TRACE(std::to_string(s.a) + "<->" + std::to_string(s.b));
    expect_swapped(plan_paths({{0, line}}, {s}, frame_of(6), o), s, o);
  }
}

TEST(PathPlanner, ConcurrentSwapsOfDifferentPairsKeepClear) {
  const PlannerOptions o;
  // Side by side, and a square whose diagonals swap at once: together they turn it half a round.
  const Formation line = preset_formation("line", 4), square = preset_formation("grid", 4);
  const std::vector<std::pair<Formation, std::vector<SwapEvent>>> cases{{line, {{0, 1, 1, 3}, {2, 3, 1.5, 3.5}}},
                                                                        {square, {{0, 3, 1, 4}, {1, 2, 1, 4}}}};
  for (const auto& [start, swaps] : cases) {
    const Trajectories tr = plan_paths({{0, start}}, swaps, frame_of(5), o);
    for (const SwapEvent& s : swaps) {
      EXPECT_NEAR(distance(tr.at(s.a, tr.frames - 1), start[s.b]), 0, 1e-9);
      EXPECT_NEAR(distance(tr.at(s.b, tr.frames - 1), start[s.a]), 0, 1e-9);
    }
    EXPECT_GE(closest_pair(tr).distance, o.min_distance - 1e-9);
  }
}

TEST(PathPlanner, SwapAtTheFrontEdgeCurvesOnTheStage) {
  PlannerOptions o;
  // 0.3 m from the front edge: only a flattened curve fits between the edge and the line.
  const Formation front = shifted(preset_formation("line", 4), 0, -o.stage_half_depth + 0.3);
  const SwapEvent s{1, 2, 1, 3};
  expect_swapped(plan_paths({{0, front}}, {s}, frame_of(4), o), s, o);
}

TEST(PathPlanner, SwapsUndoneByTheNextKeyframeStartFromTheExchangedPlaces) {
  const PlannerOptions o;
  const Formation line = preset_formation("line", 3);
  // After the swap 0 and 2 stand at each other's places; the keyframe asks for the original line.
  const Trajectories tr = plan_paths({{0, line}, {6, line, 2}}, {{0, 2, 0.5, 3.5}}, frame_of(7), o);
  EXPECT_NEAR(distance(tr.at(0, frame_of(4)), line[2]), 0, 1e-9);
  EXPECT_NEAR(distance(tr.at(0, frame_of(6)), line[0]), 0, 1e-9);
  EXPECT_GE(closest_pair(tr).distance, o.min_distance - 1e-9);
}

TEST(PathPlanner, HeadOnExchangesThroughKeyframesDetour) {
  const PlannerOptions o;
  const Formation line = preset_formation("line", 4);
  const Formation reversed(line.rbegin(), line.rend());
  Formation middle_swapped = line;
  std::swap(middle_swapped[1], middle_swapped[2]);
  for (const Formation& target : {middle_swapped, reversed}) {
    const Trajectories tr = plan_paths({{0, line}, {4, target, 3}}, {}, frame_of(5), o);
    EXPECT_GE(closest_pair(tr).distance, o.min_distance - 1e-9);
    EXPECT_LE(top_speed(tr, kFps), o.max_speed + 1e-9);
    for (int d = 0; d < 4; ++d) EXPECT_NEAR(distance(tr.at(d, frame_of(4)), target[d]), 0, 1e-9);
  }
}

double travel_cost(const Formation& from, const Formation& to, const std::vector<int>& slot) {
  double cost = 0;
  for (size_t d = 0; d < from.size(); ++d) cost += std::pow(distance(from[d], to[slot[d]]), 2);
  return cost;
}

TEST(AssignSlots, MatchesBruteForceOptimum) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> coordinate(-3, 3);
  for (int n = 1; n <= 6; ++n) {
    for (int trial = 0; trial < 20; ++trial) {
      Formation from(n), to(n);
      for (Point& p : from) p = {coordinate(rng), coordinate(rng)};
      for (Point& p : to) p = {coordinate(rng), coordinate(rng)};
      const std::vector<int> slot = assign_slots(from, to);
      std::vector<int> sorted = slot;
      std::sort(sorted.begin(), sorted.end());
      std::vector<int> identity(n);
      std::iota(identity.begin(), identity.end(), 0);
      ASSERT_EQ(sorted, identity) << "not a permutation";
      double best = std::numeric_limits<double>::infinity();
      do {
        best = std::min(best, travel_cost(from, to, identity));
      } while (std::next_permutation(identity.begin(), identity.end()));
      EXPECT_NEAR(travel_cost(from, to, slot), best, 1e-9) << "n=" << n;
    }
  }
  EXPECT_THROW(assign_slots({{0, 0}}, {}), Error);
}

// The planner's refusal, or "" when it plans.
std::string refusal(const std::vector<Keyframe>& keys, const std::vector<SwapEvent>& swaps,
                    const PlannerOptions& o = {}) {
  try {
    plan_paths(keys, swaps, 300, o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_MENTIONS(message, part) EXPECT_NE((message).find(part), std::string::npos) << (message)

TEST(PathPlanner, RefusesImpossiblePlansNamingKeyframeAndDancers) {
  const Formation line = preset_formation("line", 4);
  Formation crowded = line;
  crowded[3] = {crowded[1].x + 0.3, 0.1};
  std::string m = refusal({{0, line}, {4, crowded}}, {});
  EXPECT_MENTIONS(m, "keyframe 1 (t=4.00 s)");
  EXPECT_MENTIONS(m, "dancers 1 and 3 stand 0.32 m apart (minimum 0.50 m)");

  m = refusal({{0, line}, {4, shifted(line, 0, 4.5)}}, {});
  EXPECT_MENTIONS(m, "keyframe 1 (t=4.00 s): dancer 0");
  EXPECT_MENTIONS(m, "off the stage");

  m = refusal({{0, line}, {4, line}, {3, line}}, {});
  EXPECT_MENTIONS(m, "keyframe 2 (t=3.00 s): must come after keyframe 1 (t=4.00 s)");

  m = refusal({{0, line}, {4, line}, {6, line, 3}}, {});
  EXPECT_MENTIONS(m, "keyframe 2 (t=6.00 s)");
  EXPECT_MENTIONS(m, "before keyframe 1 (t=4.00 s)");

  m = refusal({{0, line}, {1, shifted(line, 0, 3.5)}}, {});
  EXPECT_MENTIONS(m, "keyframe 1 (t=1.00 s): dancer 0 would need 6.56 m/s");

  m = refusal({{0, line}, {4, Formation(3)}}, {});
  EXPECT_MENTIONS(m, "keyframe 1 (t=4.00 s): has 3 positions for 4 dancers");
}

TEST(PathPlanner, RefusesTransitionsThatCannotBeMadeCollisionFree) {
  // On a stage 0.4 m deep two dancers cannot pass each other 0.5 m apart.
  PlannerOptions narrow;
  narrow.stage_half_depth = 0.2;
  const Formation pair{{-1, 0}, {1, 0}}, exchanged{{1, 0}, {-1, 0}};
  const std::string m = refusal({{0, pair}, {8, exchanged, 4}}, {}, narrow);
  EXPECT_MENTIONS(m, "keyframe 1 (t=8.00 s): dancers 0 and 1 would pass 0.00 m apart (minimum 0.50 m)");
  EXPECT_MENTIONS(m, "no detour within the 4.00 s transition");

  const std::string s = refusal({{0, pair}}, {{0, 1, 1, 3}}, narrow);
  EXPECT_MENTIONS(s, "swap 0 (dancers 0 and 1, 1.00-3.00 s)");
  EXPECT_MENTIONS(s, "leave the stage");
}

TEST(PathPlanner, RefusesBadSwaps) {
  const Formation line = preset_formation("line", 4);
  EXPECT_MENTIONS(refusal({{0, line}}, {{0, 4, 1, 2}}),
                  "swap 0 (dancers 0 and 4, 1.00-2.00 s): dancer index out of range");
  EXPECT_MENTIONS(refusal({{0, line}}, {{2, 2, 1, 2}}), "swap 0 (dancers 2 and 2");
  EXPECT_MENTIONS(refusal({{0, line}}, {{0, 1, 2, 1}}), "must end after it starts");
  EXPECT_MENTIONS(refusal({{1, line}}, {{0, 1, 0, 2}}), "starts before the first keyframe");
  const std::string overlap = refusal({{0, line}, {4, shifted(line, 0, 1), 2}}, {{0, 1, 1, 3}});
  EXPECT_MENTIONS(overlap, "swap 0 (dancers 0 and 1, 1.00-3.00 s): overlaps the transition into keyframe 1 (t=4.00 s)");
  EXPECT_MENTIONS(refusal({{0, line}}, {{0, 1, 1, 3}, {1, 2, 2, 4}}),
                  "swap 1 (dancers 1 and 2, 2.00-4.00 s): overlaps swap 0");
  // A swap too fast for the top speed.
  EXPECT_MENTIONS(refusal({{0, line}}, {{0, 3, 1, 1.5}}), "swap 0 (dancers 0 and 3, 1.00-1.50 s)");
}

}  // namespace
}  // namespace troupe::control
