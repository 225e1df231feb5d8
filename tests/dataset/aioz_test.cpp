// The AIOZ-GDance reader: folder variants, split lists, the Y-up -> Z-up conversion and bad files.
#include "common/error_of.h"
#include "common/run_troupe.h"
#include "data/aioz.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "dataset_test_util.h"

namespace troupe::data {
namespace {

using testing::TempDir;

using testing::error_of;

TEST(AiozLayout, FindsFoldersSplitsAndMusic) {
  TempDir dir("layout");
  testing::write_sequence(dir / "", "b_seq", 2, 40);
  testing::write_sequence(dir / "", "a_seq", 3, 40);
  testing::write_motion_pickle(dir / "motions_smpl" / "c_seq.pkl", testing::yup_motion(2, 40));  // no music
  testing::write_split(dir / "", "train", {"a_seq", "c_seq.pkl"});
  testing::write_split(dir / "", "val", {"b_seq"});
  const DatasetLayout layout = scan_dataset(dir.str());
  ASSERT_EQ(layout.sequences.size(), 3u);
  EXPECT_EQ(layout.sequences[0].name, "a_seq");  // sorted
  EXPECT_EQ(layout.sequences[0].split, "train");
  EXPECT_EQ(layout.sequences[1].split, "val");
  EXPECT_EQ(layout.sequences[2].split, "train");  // ".pkl" in a list is tolerated
  EXPECT_EQ(layout.sequences[1].music_path, (dir / "musics" / "b_seq.wav").string());
  EXPECT_TRUE(layout.sequences[2].music_path.empty());
  EXPECT_EQ(layout.split_files.size(), 2u);
}

TEST(AiozLayout, AcceptsTheOfficialCodesMusicFolderNameAndNoSplitLists) {
  TempDir dir("musics438");
  testing::write_sequence(dir / "", "seq", 2, 40, 0, "musics438");
  const DatasetLayout layout = scan_dataset(dir.str());
  ASSERT_EQ(layout.sequences.size(), 1u);
  EXPECT_EQ(layout.sequences[0].split, "all");
  EXPECT_EQ(layout.sequences[0].music_path, (dir / "musics438" / "seq.wav").string());
}

TEST(AiozLayout, UnlistedSequencesAreUnsplitAndDoubleListingIsAnError) {
  TempDir dir("unsplit");
  testing::write_sequence(dir / "", "x", 2, 40);
  testing::write_sequence(dir / "", "y", 2, 40);
  testing::write_split(dir / "", "train", {"x"});
  EXPECT_EQ(scan_dataset(dir.str()).sequences[1].split, "unsplit");
  testing::write_split(dir / "", "test", {"x"});
  EXPECT_NE(error_of([&] { scan_dataset(dir.str()); }).find("test_split_sequence_names.txt: sequence x is also in the train split"),
            std::string::npos);
}

// A split list naming sequences that are not there (a typo, or a path out of the dataset) is a
// warning naming the list and the first names; nothing outside the dataset is read.
TEST(AiozLayout, ListedSequencesWithoutAMotionFileAreAWarning) {
  TempDir dir("missing");
  testing::write_sequence(dir / "ds", "x", 2, 40);
  testing::write_motion_pickle(dir / "outside.pkl", testing::yup_motion(2, 40));  // beside the dataset
  testing::write_split(dir / "ds", "train", {"x", "../../outside", "nope1", "nope2", "nope3"});
  const DatasetLayout layout = scan_dataset((dir / "ds").string());
  ASSERT_EQ(layout.sequences.size(), 1u);
  EXPECT_EQ(layout.sequences[0].name, "x");
  ASSERT_EQ(layout.warnings.size(), 1u);
  const std::string list = (dir / "ds" / "train_split_sequence_names.txt").string();
  EXPECT_EQ(layout.warnings[0], list + ": 4 of its 5 sequences have no motion file in " +
                                    (dir / "ds" / "motions_smpl").string() +
                                    " and are left out: \"../../outside\", \"nope1\", \"nope2\" and 1 more (names are "
                                    "file names without .pkl, not paths)");
  testing::write_split(dir / "ds", "train", {"x"});
  EXPECT_TRUE(scan_dataset((dir / "ds").string()).warnings.empty());
}

// What `troupe data info` shows of it: the warning on stderr, the summary as before.
TEST(AiozLayout, DataInfoPrintsTheWarning) {
  TempDir dir("missing_cli");
  testing::write_sequence(dir / "", "x", 2, 40);
  testing::write_split(dir / "", "val", {"x", "gone"});
  const auto r = troupe::testing::run_troupe("data info " + dir.str());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(troupe::testing::contains(r.output, "[warning] " + (dir / "val_split_sequence_names.txt").string() +
                                                      ": 1 of its 2 sequences have no motion file"))
      << r.output;
}

TEST(AiozLayout, NoMotionFolderNamesTheRoot) {
  TempDir dir("empty");
  EXPECT_NE(error_of([&] { scan_dataset(dir.str()); }).find(dir.str() + ": no motion folder"), std::string::npos);
}

// The committed CPython fixture: smpl_poses[i] = (i % 61) * 0.125 - 3 and root_trans[i] =
// (i % 61) * 0.5 - 1.25 over the flat index (tests/data/pickle/make_fixtures.py).
TEST(AiozRead, CPythonPickleIsTurnedZupOnce) {
  const GroupSequence s = read_sequence(std::string(TROUPE_TEST_DATA) + "/pickle/aioz_motion_p4.pkl", "fixture");
  EXPECT_EQ(s.dancers(), 2);
  EXPECT_EQ(s.frames(), 5);
  // Dancer 1, frame 3: flat index (1*5+3)*3 = 24 -> (10.75, 11.25, 11.75) Y-up -> (x, -z, y).
  const auto trans = s.motion.trans[1][3];
  EXPECT_DOUBLE_EQ(trans[0].item<double>(), 10.75);
  EXPECT_DOUBLE_EQ(trans[1].item<double>(), -11.75);
  EXPECT_DOUBLE_EQ(trans[2].item<double>(), 11.25);
  // Local (non-root) rotations are untouched: dancer 1, frame 2, joint 1 starts at flat (1*5+2)*72+3.
  const auto joint1 = s.motion.poses[1][2][1];
  EXPECT_DOUBLE_EQ(joint1[0].item<double>(), ((7 * 72 + 3) % 61) * 0.125 - 3.0);
}

TEST(AiozRead, SixtyNineValuePosesTakeTheRootFromSmplOrients) {
  TempDir dir("orients");
  const auto m = testing::yup_motion(2, 6);
  PickleItems items;
  items.emplace_back(PickleValue::str("smpl_poses"), float32_array(m.poses.narrow(2, 3, 69)));
  items.emplace_back(PickleValue::str("smpl_orients"), float32_array(m.poses.narrow(2, 0, 3)));
  items.emplace_back(PickleValue::str("root_trans"), float32_array(m.trans));
  write_pickle((dir / "s.pkl").string(), PickleValue::dict(items));
  const GroupSequence joined = read_sequence((dir / "s.pkl").string(), "s");
  testing::write_motion_pickle(dir / "full.pkl", m);
  const GroupSequence full = read_sequence((dir / "full.pkl").string(), "full");
  EXPECT_TRUE(torch::equal(joined.motion.poses, full.motion.poses));
}

TEST(AiozRead, BadFilesGiveErrorsNamingTheFile) {
  TempDir dir("bad");
  const auto path = (dir / "bad.pkl").string();
  const auto m = testing::yup_motion(2, 6);
  auto write = [&](std::vector<std::pair<std::string, PickleValue>> entries) {
    PickleItems items;
    for (auto& [key, value] : entries) items.emplace_back(PickleValue::str(key), value);
    write_pickle(path, PickleValue::dict(items));
  };
  auto expect = [&](const std::string& problem) {
    const std::string message = error_of([&] { read_sequence(path, "bad"); });
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find(problem), std::string::npos) << message;
  };
  write({{"smpl_poses", float32_array(m.poses)}});
  expect("no root_trans or pos key");
  write({{"smpl_poses", float32_array(m.poses.narrow(2, 0, 70))}, {"root_trans", float32_array(m.trans)}});
  expect("smpl_poses has shape (2, 6, 70)");
  write({{"smpl_poses", float32_array(m.poses)}, {"root_trans", float32_array(m.trans.narrow(0, 0, 1))}});
  expect("smpl_poses has 2 dancers x 6 frames but root_trans has 1 x 6");
  auto poses = m.poses.clone();
  poses[1][4][7] = std::nan("");
  write({{"smpl_poses", float32_array(poses)}, {"root_trans", float32_array(m.trans)}});
  expect("smpl_poses holds NaN");
  write({{"smpl_poses", PickleValue::str("oops")}, {"root_trans", float32_array(m.trans)}});
  expect("smpl_poses is a str");
  const std::string whole = pickle_bytes(PickleValue::dict({{PickleValue::str("root_trans"), float32_array(m.trans)}}));
  std::ofstream(path, std::ios::binary) << whole.substr(0, whole.size() / 2);
  expect("");  // truncated: the pickle reader's error, still naming the file
}

TEST(AiozRead, TcdiffSplitCopiesUseQAndPos) {
  TempDir dir("qpos");
  const auto m = testing::yup_motion(3, 6);
  PickleItems items;
  items.emplace_back(PickleValue::str("q"), float32_array(m.poses));
  items.emplace_back(PickleValue::str("pos"), float32_array(m.trans));
  write_pickle((dir / "s.pkl").string(), PickleValue::dict(items));
  EXPECT_EQ(read_sequence_size((dir / "s.pkl").string()).dancers, 3);
  EXPECT_EQ(read_sequence_size((dir / "s.pkl").string()).frames, 6);
}

}  // namespace
}  // namespace troupe::data
