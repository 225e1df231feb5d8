#include "control/plan.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/input.h"
#include "measure.h"

namespace troupe::control {
namespace {

// A 40 s song at 120 BPM in 4/4: a beat every 0.5 s, a bar every 2 s.
BeatGrid song() {
  BeatGrid grid;
  for (int b = 0; b < 80; ++b) grid.beat_times.push_back(0.5 * b);
  grid.duration = 40;
  return grid;
}

const std::string kExample = TROUPE_EXAMPLES "/plans/line_v_circle_4.json";

TEST(Plan, ExampleResolvesToBarsAndPlansCleanly) {
  const FormationPlan plan = load_plan(kExample, 4, song());
  ASSERT_EQ(plan.keyframes.size(), 3u);
  EXPECT_DOUBLE_EQ(plan.keyframes[0].time, 0);
  EXPECT_DOUBLE_EQ(plan.keyframes[1].time, 8);
  EXPECT_DOUBLE_EQ(plan.keyframes[1].transition, 2);  // the plan's default, 4 beats
  EXPECT_DOUBLE_EQ(plan.keyframes[2].time, 20);
  EXPECT_DOUBLE_EQ(plan.keyframes[2].transition, 4);  // its own 8 beats
  ASSERT_EQ(plan.swaps.size(), 2u);
  EXPECT_DOUBLE_EQ(plan.swaps[0].start, 12);
  EXPECT_DOUBLE_EQ(plan.swaps[0].end, 14);
  EXPECT_DOUBLE_EQ(plan.swaps[1].start, 28);
  EXPECT_DOUBLE_EQ(plan.swaps[1].end, 30);
  EXPECT_NEAR(min_pairwise_distance(plan.keyframes[0].positions), 1.2, 1e-9);
  EXPECT_NEAR(min_pairwise_distance(plan.keyframes[1].positions), 1.0, 1e-9);

  const Trajectories tr = plan_paths(plan.keyframes, plan.swaps, 40 * 30, plan.options);
  EXPECT_GE(closest_pair(tr).distance, 0.5 - 1e-9);
  EXPECT_TRUE(on_stage(tr, plan.options));
  EXPECT_LE(top_speed(tr, 30), plan.options.max_speed);
  for (const SwapEvent& s : plan.swaps) {
    const int begin = static_cast<int>(std::lround(s.start * 30)), end = static_cast<int>(std::lround(s.end * 30));
    EXPECT_NEAR(distance(tr.at(s.a, end), tr.at(s.b, begin)), 0, 1e-9);
    EXPECT_NEAR(distance(tr.at(s.b, end), tr.at(s.a, begin)), 0, 1e-9);
  }
}

FormationPlan parse(const std::string& text, int dancers = 4) { return parse_plan(text, "plan.json", dancers, song()); }

TEST(Plan, KeyframesAndSwapsOnBeats) {
  const FormationPlan plan = parse(R"({"keyframes": [
      {"time": 1.25, "formation": "line"}, {"bar": 8, "formation": "grid"},
      {"beat": 64, "positions": [[0,0],[1,0],[2,0],[3,0]], "transition": 4}],
    "swaps": [{"dancers": [0, 1], "beat": 40, "beats": 4}, {"dancers": [2, 3], "start": 20, "end": 22.5}]})");
  EXPECT_DOUBLE_EQ(plan.keyframes[0].time, 1.25);
  EXPECT_DOUBLE_EQ(plan.keyframes[1].time, 16);
  EXPECT_DOUBLE_EQ(plan.keyframes[1].transition, 2);
  EXPECT_DOUBLE_EQ(plan.keyframes[2].time, 32);
  EXPECT_DOUBLE_EQ(plan.keyframes[2].transition, 2);
  EXPECT_DOUBLE_EQ(plan.keyframes[2].positions[3].x, 3);
  EXPECT_DOUBLE_EQ(plan.swaps[0].start, 20);
  EXPECT_DOUBLE_EQ(plan.swaps[0].end, 22);
  EXPECT_DOUBLE_EQ(plan.swaps[1].end, 22.5);
  EXPECT_DOUBLE_EQ(plan.options.min_distance, 0.5);
  EXPECT_NO_THROW(plan_paths(plan.keyframes, plan.swaps, 40 * 30, plan.options));
}

TEST(Plan, PresetSlotsGoToTheNearestDancersAfterSwaps) {
  // Dancers start in reverse order; the next line is one metre back, so each walks straight back.
  const FormationPlan plan = parse(R"({"keyframes": [
      {"time": 0, "positions": [[1.5,0],[0.5,0],[-0.5,0],[-1.5,0]]},
      {"bar": 2, "formation": "line", "center": [0, 1]},
      {"bar": 6, "formation": "line"}],
    "swaps": [{"dancers": [0, 3], "bar": 3}]})");
  for (int d = 0; d < 4; ++d) EXPECT_DOUBLE_EQ(plan.keyframes[1].positions[d].x, plan.keyframes[0].positions[d].x);
  // After 0 and 3 swapped, 0 stands on the left, so it takes the left slot of the last line.
  EXPECT_DOUBLE_EQ(plan.keyframes[2].positions[0].x, -1.5);
  EXPECT_DOUBLE_EQ(plan.keyframes[2].positions[3].x, 1.5);
}

TEST(Plan, WithoutBeatsTransitionsFillTheGap) {
  const FormationPlan plan = parse_plan(R"({"keyframes": [{"time": 0, "formation": "line"},
      {"time": 5, "formation": "arc"}]})",
                                        "p.json", 3, BeatGrid{});
  EXPECT_DOUBLE_EQ(plan.keyframes[1].transition, -1);
}

std::string refusal(const std::string& text, int dancers = 4) {
  try {
    parse(text, dancers);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_MENTIONS(message, part) EXPECT_NE((message).find(part), std::string::npos) << (message)

TEST(Plan, ErrorsNameTheSourceAndThePlace) {
  EXPECT_MENTIONS(refusal("{\"keyframes\": [ {\"time\": 0,"), "plan.json: not valid JSON");
  EXPECT_MENTIONS(refusal("[]"), "plan.json: plan: must be a JSON object");
  EXPECT_MENTIONS(refusal("{}"), "plan.json: plan: needs a non-empty \"keyframes\" array");
  EXPECT_MENTIONS(refusal(R"({"keyframes": [{"time": 0, "formation": "line"}], "spacng": 1})"),
                  "plan.json: plan: unknown field \"spacng\"");
  EXPECT_MENTIONS(refusal(R"({"keyframes": [{"time": 0, "formation": "line"},
      {"beat": 64, "positions": [[0,0],[1,0],[2,0]]}]})"),
                  "plan.json: keyframe 1 (t=32.00 s): has 3 positions for 4 dancers");
  EXPECT_MENTIONS(refusal(R"({"keyframes": [{"time": 0, "formation": "line"}, {"bar": 25, "formation": "v"}]})"),
                  "plan.json: keyframe 1 (t=50.00 s): is at 50.00 s, after the song ends at 40.00 s");
  EXPECT_MENTIONS(refusal(R"({"keyframes": [{"time": 10, "formation": "line"}, {"time": 4, "formation": "v"}]})"),
                  "plan.json: keyframe 1 (t=4.00 s): must come after keyframe 0 at 10.00 s");
  const std::string unknown = refusal(R"({"keyframes": [{"time": 0, "formation": "hexagon"}]})");
  EXPECT_MENTIONS(unknown, "plan.json: keyframe 0 (t=0.00 s): unknown formation \"hexagon\"");
  EXPECT_MENTIONS(unknown, "diamond");
  EXPECT_MENTIONS(refusal(R"({"keyframes": [{"formation": "line"}]})"),
                  "plan.json: keyframe 0: needs exactly one of \"time\", \"bar\" and \"beat\"");
  EXPECT_MENTIONS(refusal(R"({"keyframes": [{"time": 0}]})"),
                  "plan.json: keyframe 0 (t=0.00 s): needs exactly one of \"formation\"");
  EXPECT_MENTIONS(refusal(R"({"keyframes": [{"time": "zero", "formation": "line"}]})"),
                  "plan.json: keyframe 0: \"time\" must be a number");
  EXPECT_MENTIONS(refusal(R"({"keyframes": [{"time": 0, "formation": "line"},
      {"bar": 1, "formation": "v", "transition": 8}]})"),
                  "plan.json: keyframe 1 (t=2.00 s): its transition would start at -2.00 s");
  // One line to stand in, and the swap under test.
  auto swap_refusal = [](const std::string& swap) {
    return refusal(R"({"keyframes": [{"time": 0, "formation": "line"}], "swaps": [)" + swap + "]}");
  };
  EXPECT_MENTIONS(swap_refusal(R"({"dancers": [0, 4], "bar": 2})"),
                  "plan.json: swap 0: dancer 4 is out of range (4 dancers)");
  EXPECT_MENTIONS(swap_refusal(R"({"bar": 2})"), "plan.json: swap 0: needs \"dancers\": [a, b]");
  EXPECT_MENTIONS(swap_refusal(R"({"dancers": [0, 1], "start": 38, "end": 41})"),
                  "plan.json: swap 0: is at 41.00 s, after the song ends");
  EXPECT_MENTIONS(swap_refusal(R"({"dancers": [0, 1], "start": 3})"), "plan.json: swap 0: missing \"end\"");
  EXPECT_MENTIONS(swap_refusal(R"({"dancers": [0, 1], "bar": 2, "start": 3, "end": 4})"),
                  "plan.json: swap 0: needs exactly one of \"bar\", \"beat\" or \"start\" and \"end\"");
  const std::string no_beats = [] {
    try {
      parse_plan(R"({"keyframes": [{"bar": 1, "formation": "line"}]})", "p.json", 2, BeatGrid{});
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  }();
  EXPECT_MENTIONS(no_beats, "p.json: keyframe 0: \"bar\" needs the song's beats");
  EXPECT_THROW(load_plan("/nonexistent/plan.json", 4, song()), Error);
}

// One keyframe of a line, with `fields` added to the plan's top level.
std::string plan_with(const std::string& fields) {
  return R"({"keyframes": [{"time": 0, "formation": "line"}], )" + fields + "}";
}

// A swap before the first keyframe (found by fuzz_plan: it indexed a formation not yet read and
// crashed `troupe generate`) is refused naming it, as the planner would.
TEST(Plan, ASwapBeforeTheFirstKeyframeIsRefusedNamingIt) {
  EXPECT_EQ(refusal(R"({"keyframes": [{"bar": 2, "formation": "line"}, {"bar": 6, "formation": "circle"}],
                       "swaps": [{"dancers": [0, 3], "bar": 1}]})"),
            "plan.json: swap 0 (t=2.00 s): starts before the first keyframe (t=4.00 s), which the group holds from "
            "the start");
}

TEST(PlanLimits, SpeedsAndDistancesMustBePositiveAndBounded) {
  EXPECT_MENTIONS(refusal(plan_with(R"("max_speed": 0)")),
                  "plan.json: plan: \"max_speed\" is 0 m/s, expected more than 0 and at most 10");
  EXPECT_MENTIONS(refusal(plan_with(R"("max_speed": -2)")), "plan.json: plan: \"max_speed\" is -2 m/s");
  EXPECT_MENTIONS(refusal(plan_with(R"("min_distance": -0.5)")), "plan.json: plan: \"min_distance\" is -0.5 m");
  EXPECT_MENTIONS(refusal(plan_with(R"("min_distance": 0)")), "plan.json: plan: \"min_distance\" is 0 m");
  EXPECT_MENTIONS(refusal(plan_with(R"("spacing": 1e9)")),
                  "plan.json: plan: \"spacing\" is 1e+09 m, expected more than 0 and at most 12");
  EXPECT_MENTIONS(refusal(R"({"keyframes": [{"time": 0, "formation": "line", "spacing": -1}]})"),
                  "plan.json: keyframe 0 (t=0.00 s): \"spacing\" is -1 m");
  EXPECT_EQ(refusal(plan_with(R"("max_speed": 10, "min_distance": 0.1, "spacing": 1.5)")), "");
}

TEST(PlanLimits, PointsMustBeOnTheStage) {
  EXPECT_MENTIONS(refusal(R"({"keyframes": [{"time": 0, "formation": "line", "center": [1e30, 0]}]})"),
                  "plan.json: keyframe 0 (t=0.00 s): the center [1e+30, 0] is off the stage (|x| <= 6 m, |y| <= 4 m)");
  EXPECT_MENTIONS(refusal(R"({"keyframes": [{"time": 0, "positions": [[0,0],[1,0],[2,0],[0,1e30]]}]})"),
                  "plan.json: keyframe 0 (t=0.00 s): dancer 3 [0, 1e+30] is off the stage");
  EXPECT_MENTIONS(refusal(R"({"keyframes": [{"time": 0, "positions": [[0,0],[1,0],[2,0],[-6.5,0]]}]})"),
                  "dancer 3 [-6.5, 0] is off the stage");
  EXPECT_EQ(refusal(R"({"keyframes": [{"time": 0, "positions": [[-6,-4],[6,4],[-6,4],[6,-4]]}]})"), "");
}

TEST(PlanLimits, KeyframesAndSwapsAreCapped) {
  std::string keyframes;
  for (int k = 0; k < 5001; ++k) keyframes += std::string(k ? "," : "") + R"({"time": 0, "formation": "line"})";
  EXPECT_MENTIONS(refusal("{\"keyframes\": [" + keyframes + "]}"),
                  "plan.json: plan: has 5001 keyframes, more than the 5000 allowed");
  std::string swaps;
  for (int k = 0; k < 100000; ++k) swaps += std::string(k ? "," : "") + R"({"dancers": [0, 1], "bar": 2})";
  EXPECT_MENTIONS(refusal(plan_with("\"swaps\": [" + swaps + "]")),
                  "plan.json: plan: has 100000 swaps, more than the 5000 allowed");
}

TEST(PlanLimits, ADancerIndexPast32BitsIsNotWrappedIntoRange) {
  EXPECT_MENTIONS(refusal(plan_with(R"("swaps": [{"dancers": [4294967296, 1], "bar": 2}])")),
                  "plan.json: swap 0: dancer 4294967296 is out of range (4 dancers)");
  EXPECT_MENTIONS(refusal(plan_with(R"("swaps": [{"dancers": [0, 18446744073709551615], "bar": 2}])")),
                  "plan.json: swap 0: dancer 18446744073709551615 is out of range");
}

// Whatever a plan holds, a message quotes a few dozen characters of it at most.
TEST(PlanLimits, LongStringsAreQuotedShort) {
  const std::string huge(8u << 20, 'q');  // the battery used 50 MB; the cut is the same
  for (const std::string& text :
       {R"({"keyframes": [{"time": 0, "formation": ")" + huge + "\"}]}", plan_with("\"" + huge + "\": 1"),
        R"({"keyframes": [{"time": 0, "formation": ")" + huge}) {
    const std::string message = refusal(text);
    EXPECT_MENTIONS(message, "plan.json: ");
    EXPECT_LT(message.size(), 400u) << message.substr(0, 400);
  }
  EXPECT_MENTIONS(refusal(R"({"keyframes": [{"time": 0, "formation": ")" + huge + "\"}]}"),
                  "unknown formation \"" + std::string(kQuoteChars, 'q') + "...\" (8388608 bytes)");
}

TEST(PlanLimits, NumbersPastADoubleAreAnErrorNamingThePlan) {
  EXPECT_MENTIONS(refusal(R"({"keyframes": [{"time": 1e999, "formation": "line"}]})"), "plan.json: not valid JSON");
}

TEST(PlanFile, ADirectoryIsAnErrorNamingIt) {
  const std::string dir = ::testing::TempDir();
  try {
    load_plan(dir, 4, song());
    FAIL() << "read a directory as a plan";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), dir + ": is a directory, expected a formation plan (JSON)");
  }
}

}  // namespace
}  // namespace troupe::control
