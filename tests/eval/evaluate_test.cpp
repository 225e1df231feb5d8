#include "eval/evaluate.h"

#include <gtest/gtest.h>

#include <cmath>

#include "bodies.h"
#include "common/box_body.h"
#include "core/error.h"

namespace troupe::eval {
namespace {

// Groups of 3 dancers, 160 frames, 1.5 m apart, with a beat every 0.5 s and a requested
// trajectory equal to the sway path.
std::vector<GroupClip> clips(int count, int seed) {
  std::vector<GroupClip> out;
  for (int i = 0; i < count; ++i) {
    const auto roots = testing::standing_roots(3, 160, 1.5, seed + i);
    const auto poses = testing::dancing_poses(3, 160, 0.4, seed + i);
    GroupClip c;
    c.joints = testing::body_zup(poses, roots);
    c.smpl = {motion::yup_to_zup({poses, torch::zeros_like(roots)}).poses, roots};
    for (double t = 0.25; t < 160 / 30.0; t += 0.5) c.music_beat_times.push_back(t);
    c.requested_trajectory = roots.slice(2, 0, 2).clone();
    out.push_back(c);
  }
  return out;
}

TEST(Protocols, AreNamedAndCarryTheirConstants) {
  for (const auto& name : protocol_names()) EXPECT_EQ(protocol_named(name).name, name);
  EXPECT_THROW(protocol_named("fact"), Error);
  const auto gcd = to_json(protocol_named("gcd"));
  EXPECT_EQ(gcd["kinetic"]["buggy_acceleration"], true);
  EXPECT_DOUBLE_EQ(gcd["kinetic"]["frame_time"].get<double>(), 1.0 / 30.0);
  EXPECT_EQ(gcd["group"]["drop_zero_scores"], true);
  EXPECT_EQ(gcd["tif"]["capsules"].size(), 23u);
  const auto clean = to_json(protocol_named("clean"));
  EXPECT_EQ(clean["kinetic"]["buggy_acceleration"], false);
  EXPECT_EQ(clean["clips"]["chunk_frames"], 150);
  EXPECT_EQ(to_json(protocol_named("bailando"))["beats"]["mmc"], "bailando");
}

TEST(Evaluate, ReportsEveryMetricUnderEachProtocol) {
  const auto generated = clips(3, 10), reference = clips(4, 20);
  for (const auto& name : protocol_names()) {
    const auto report = evaluate(generated, reference, protocol_named(name));
    EXPECT_EQ(report["protocol"]["name"], name);
    const auto& m = report["metrics"];
    for (const char* family : {"kinetic", "geometric", "gmr"}) {
      EXPECT_TRUE(std::isfinite(m[family]["fid"].get<double>())) << name << " " << family;
      EXPECT_GT(m[family]["div"].get<double>(), 0.0) << name << " " << family;
    }
    for (const char* key :
         {"mmc", "beat_align_fact", "beat_align_bailando", "gmc", "gmc_codancers", "pfc", "freezing_rate"})
      EXPECT_TRUE(m[key].is_number()) << name << " " << key;
    EXPECT_TRUE(m["tif"]["unordered_pairs_per_frame"].is_number());
    EXPECT_NEAR(m["formation_fidelity"]["mean_distance"].get<double>(), 0.0, 1e-12) << "roots follow the request";
    EXPECT_NEAR(m["root_spacing"]["minimum_distance"].get<double>(), 1.5, 0.3);
    EXPECT_EQ(m["kinetic"]["generated_samples"], 9) << "3 clips x 3 dancers, one window each";
  }
}

TEST(Evaluate, GeneratedEqualToReferenceScoresZeroDistance) {
  const auto set = clips(3, 30);
  const auto m = evaluate(set, set, protocol_named("clean"))["metrics"];
  EXPECT_NEAR(m["kinetic"]["fid"].get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(m["gmr"]["fid"].get<double>(), 0.0, 1e-6);
}

TEST(Evaluate, CleanProtocolCutsWindowsAndBadInputIsRejected) {
  auto longer = clips(2, 40);
  for (auto& c : longer) c = {torch::cat({c.joints, c.joints}, 1), c.music_beat_times, {}, {}, {}};  // 320 frames
  const auto report = evaluate(longer, longer, protocol_named("clean"));
  EXPECT_EQ(report["counts"]["generated_chunks"], 4);  // 2 windows of 150 per clip
  EXPECT_TRUE(report["metrics"]["formation_fidelity"]["mean_distance"].is_null());
  EXPECT_THROW(evaluate(clips(1, 1), longer, protocol_named("gcd")), Error);
  auto broken = clips(2, 50);
  broken[1].joints = broken[1].joints.slice(2, 0, 22);
  EXPECT_THROW(evaluate(broken, longer, protocol_named("gcd")), Error);
}

TEST(Evaluate, WithoutReferenceReportsWhatNeedsNoGroundTruth) {
  const auto generated = clips(3, 70);
  const auto m = evaluate_without_reference(generated, protocol_named("clean"))["metrics"];
  for (const char* key : {"kinetic", "geometric", "gmr", "gmc_codancers"}) EXPECT_FALSE(m.contains(key)) << key;
  for (const char* key : {"mmc", "beat_align_bailando", "gmc", "pfc", "freezing_rate"})
    EXPECT_TRUE(m[key].is_number()) << key;
  // The same figures as with a reference.
  const auto with_reference = evaluate(generated, clips(3, 80), protocol_named("clean"))["metrics"];
  for (const char* key : {"pfc", "gmc", "floor_motion", "root_spacing", "foot_skating"}) EXPECT_EQ(m[key], with_reference[key]) << key;
  EXPECT_THROW(evaluate_without_reference({}, protocol_named("clean")), Error);
}

TEST(Evaluate, PlantedFootSpeedIsTheFeetsSpeedWhereTheClipMarksContact) {
  // Standing bodies gliding along x at 0.6 m/s (0.02 m/frame), every foot marked in contact on
  // the first 100 frames only: the planted speed is the glide's, whatever the other frames do.
  auto set = clips(2, 90);
  for (auto& c : set) {
    auto roots = torch::zeros({3, 160, 3}, torch::kFloat64);
    roots.select(2, 0) = 0.02 * torch::arange(160, torch::kFloat64) + torch::arange(3, torch::kFloat64).unsqueeze(1) * 2;
    roots.select(2, 2).fill_(0.95);
    c.joints = testing::body_zup(testing::arms_down_pose(160).expand({3, 160, 24, 3}), roots);
    c.contacts = torch::zeros({3, 160, 4}, torch::kFloat64);
    c.contacts.slice(1, 0, 100).fill_(1.0);
    c.smpl = {};
  }
  const auto m = evaluate_without_reference(set, protocol_named("clean"))["metrics"];
  EXPECT_NEAR(m["foot_skating"]["planted_speed_mps"].get<double>(), 0.6, 1e-9);
  EXPECT_NEAR(m["floor_motion"]["speed_median_mps"].get<double>(), 0.6, 1e-9);
  // Without contacts in the clip they come from the motion: 0.6 m/s is above the 0.3 m/s
  // contact threshold, so no frame counts and there is nothing to score.
  for (auto& c : set) c.contacts = torch::Tensor();
  EXPECT_TRUE(evaluate_without_reference(set, protocol_named("clean"))["metrics"]["foot_skating"]["planted_speed_mps"].is_null());
}

TEST(Evaluate, ScoredWindowsCountTheChunksEvaluateScores) {
  const auto clean = protocol_named("clean"), bailando = protocol_named("bailando");
  // clean: 150-frame windows every 150 frames; a shorter clip is one window.
  EXPECT_EQ(scored_windows(149, clean, true), 1);
  EXPECT_EQ(scored_windows(299, clean, false), 1);
  EXPECT_EQ(scored_windows(300, clean, true), 2);
  // Bailando scores whole clips, generated ones cut to 20 s first.
  EXPECT_EQ(scored_windows(5000, bailando, true), 1);
  EXPECT_EQ(scored_windows(5000, bailando, false), 1);
  auto longer = clips(2, 60);
  const auto& j = longer[0].joints;
  longer[0] = {torch::cat({j, j, j}, 1), longer[0].music_beat_times, {}, {}, {}};  // 480 frames
  const auto report = evaluate(longer, longer, clean);
  EXPECT_EQ(scored_windows(480, clean, true), 3);  // starts 0, 150, 300
  EXPECT_EQ(report["counts"]["generated_chunks"].get<int64_t>(), 3 + scored_windows(160, clean, true));
}

TEST(Evaluate, TifUsesTheSmplMeshWhenOneIsGiven) {
  // Dancers 1.5 m apart: the capsule body rarely touches, cubes of half-size 1 m always overlap.
  const auto set = clips(2, 70);
  auto protocol = protocol_named("clean");
  EXPECT_LT(evaluate(set, set, protocol)["metrics"]["tif"]["unordered_pairs_per_frame"].get<double>(), 0.5);
  protocol.tif_mesh = std::make_shared<const motion::SmplBody>(troupe::testing::cube_body(1.0));
  const auto report = evaluate(set, set, protocol);
  // Neighbours (2 of the 3 pairs) are at most 1.7 m apart, inside the cubes' inscribed spheres;
  // the outer pair may touch when the turning cubes point their corners (reach 1.73 m) at each other.
  const double tif = report["metrics"]["tif"]["unordered_pairs_per_frame"].get<double>();
  EXPECT_GE(tif, 2.0);
  EXPECT_LE(tif, 3.0);
  EXPECT_NE(report["protocol"]["tif"]["body"].get<std::string>().find("SMPL mesh"), std::string::npos);
  auto joints_only = set;
  for (auto& c : joints_only) c.smpl = {};
  EXPECT_THROW(evaluate(joints_only, set, protocol), Error);
}

}  // namespace
}  // namespace troupe::eval
