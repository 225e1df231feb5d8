// What generation and editing read back: the edited spans report.json's edit history gives the
// viewer (trims renumber earlier spans), and start poses from motion files.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../dataset/dataset_test_util.h"
#include "common/error_of.h"
#include "data/aioz.h"
#include "generate/output.h"
#include "generate/start_pose.h"
#include "motion/representation.h"

namespace troupe::generate {
namespace {

using nlohmann::json;

json regenerated(std::vector<int> dancers, int first, int end) {
  return {{"dancers", dancers}, {"regenerated_frames", {first, end}}};
}

TEST(EditedSpans, ListWellFormedSpansThatFitTheDance) {
  const json report = {{"edits",
                        {regenerated({1}, 22, 98), regenerated({0, 2}, 90, 150), regenerated({3}, 0, 30),
                         regenerated({0}, 140, 160), json{{"dancers", "all"}}, 7}}};
  const auto spans = edited_spans(report, 3, 150);
  ASSERT_EQ(spans.size(), 2u);  // dancer 3 does not exist, frame 160 is past the end, two are malformed
  EXPECT_EQ(spans[0].dancers, std::vector<int>{1});
  EXPECT_EQ(spans[0].first_frame, 22);
  EXPECT_EQ(spans[1].end_frame, 150);
}

TEST(EditedSpans, ATrimRenumbersTheSpansBeforeItAndDropsWhatItCut) {
  // Spans 22-98 and 100-140, then a trim to 1-4 s (frames 30-120), then a span of the trimmed dance.
  const json report = {{"edits",
                        {regenerated({1}, 22, 98), regenerated({0}, 125, 140),
                         json{{"trimmed", true}, {"from_s", 1.0}, {"to_s", 4.0}}, regenerated({2}, 10, 20)}}};
  const auto spans = edited_spans(report, 3, 90);
  ASSERT_EQ(spans.size(), 2u);
  EXPECT_EQ(spans[0].first_frame, 0);  // 22-98 keeps its part from frame 30 on
  EXPECT_EQ(spans[0].end_frame, 68);
  EXPECT_EQ(spans[1].dancers, std::vector<int>{2});  // 125-140 was cut away
  EXPECT_EQ(spans[1].first_frame, 10);
  // A malformed trim record changes nothing.
  const json odd = {{"edits", {regenerated({1}, 22, 98), json{{"trimmed", "yes"}, {"from_s", 1.0}}}}};
  EXPECT_EQ(edited_spans(odd, 3, 150).size(), 1u);
}

TEST(StartPose, IsTheFrameOfTheDancerAskedForAndRefusesOthers) {
  testing::TempDir dir("start_pose");
  testing::write_sequence(dir / "data", "s1", 2, 12, 0.5);
  const std::string pkl = (dir / "data" / "motions_smpl" / "s1.pkl").string();
  const auto sequence = data::read_sequence(pkl, "s1");
  const StartPose pose = read_start_pose(pkl, 1, 5);
  EXPECT_TRUE(torch::equal(pose.poses, sequence.motion.poses[1][5]));
  EXPECT_DOUBLE_EQ(pose.height, sequence.motion.trans[1][5][2].item<double>());
  EXPECT_NE(testing::error_of([&] { read_start_pose(pkl, 2, 0); }).find("has dancers 0 to 1, not 2"), std::string::npos);
  EXPECT_NE(testing::error_of([&] { read_start_pose(pkl, 0, 12); }).find("has frames 0 to 11, not 12"), std::string::npos);
  EXPECT_NE(testing::error_of([&] { read_start_pose(pkl + ".txt"); }).find("not a motion file for --start-pose"),
            std::string::npos);
}

TEST(StartPose, IsTheKnownFirstFrameOfTheFirstWindow) {
  testing::TempDir dir("start_pose_known");
  testing::write_sequence(dir / "data", "s1", 1, 4, 0.0);
  const auto sequence = data::read_sequence((dir / "data" / "motions_smpl" / "s1.pkl").string(), "s1");
  const auto normalizer = motion::Normalizer::fit(torch::randn({50, motion::kFrameDim}, torch::kFloat64));
  const StartPose pose{sequence.motion.poses[0][2], 0.9};
  const auto known = start_pose_known(pose, normalizer, 3, 8);
  ASSERT_EQ(known.values.sizes(), (std::vector<int64_t>{1, 3, 8, motion::kFrameDim}));
  EXPECT_EQ(known.mask.sum().item<int64_t>(), motion::kRot6dEnd - motion::kRootEnd + 1);  // height and rotations of frame 0
  EXPECT_FALSE(known.mask[0][0][0][motion::kTrajectoryBegin].item<bool>());            // the path stays the condition
  EXPECT_FALSE(known.mask[0][0][1].any().item<bool>());
  // Every dancer's frame 0 decodes back to the pose.
  const auto metric = normalizer.unnormalize_unclipped(known.values[0].select(1, 0).to(torch::kFloat64));
  const auto decoded = motion::decode_motion(metric.unsqueeze(1));
  for (int64_t d = 0; d < 3; ++d) {
    EXPECT_TRUE(torch::allclose(decoded.motion.poses[d][0], pose.poses, 1e-4, 1e-4)) << d;
    EXPECT_NEAR(decoded.motion.trans[d][0][2].item<double>(), 0.9, 1e-5);
  }
}

}  // namespace
}  // namespace troupe::generate
