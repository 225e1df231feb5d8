// Preparation and the cache: window counts, stored values against the source data computed
// directly, the normalizer, stale and damaged caches, resuming, and bad sequences.
#include "common/error_of.h"
#include "data/prepare.h"

#include <gtest/gtest.h>

#include "audio/slice.h"
#include "core/error.h"
#include "data/aioz.h"
#include "dataset_test_util.h"
#include "motion/representation.h"

namespace troupe::data {
namespace {

using testing::TempDir;
namespace fs = std::filesystem;

using testing::error_of;

PrepareOptions one_second_windows() {
  PrepareOptions options;
  options.cache.window = 30;
  options.cache.stride = 15;
  options.threads = 2;
  return options;
}

// train: s1 (2 dancers, 2.5 s), s2 (3 dancers, 2 s); val: s3 (2 dancers, 50 frames).
void write_three_sequences(const TempDir& dir) {
  testing::write_sequence(dir / "", "s1", 2, 75, 0.0);
  testing::write_sequence(dir / "", "s2", 3, 60, 1.0);
  testing::write_sequence(dir / "", "s3", 2, 50, 2.0);
  testing::write_split(dir / "", "train", {"s1", "s2"});
  testing::write_split(dir / "", "val", {"s3"});
}

TEST(Windows, StartsFollowTheStrideAndStopAtTheShorterOfMusicAndMotion) {
  CacheOptions paper;  // L 120, stride 15
  EXPECT_EQ(window_starts(300, 100, paper).size(), 13u);  // 0, 15, ..., 180
  EXPECT_EQ(window_starts(300, 100, paper).back(), 180);
  EXPECT_EQ(window_starts(300, 5, paper).size(), 5u);  // the music runs out first
  EXPECT_TRUE(window_starts(119, 100, paper).empty());
  CacheOptions official;
  official.window = 150;
  EXPECT_EQ(window_starts(150, 1, official), std::vector<int64_t>{0});
}

TEST(Prepare, StoredWindowsEqualTheSourceEncodedDirectly) {
  TempDir data("src"), work("cache");
  write_three_sequences(data);
  const std::string cache_dir = (work / "cache").string();
  const PrepareReport report = prepare_dataset(data.str(), cache_dir, one_second_windows());
  EXPECT_EQ(report.sequences, 3u);
  // Audio windows int(1·22050) every 11025 samples: 4, 3 and 2; motion windows fit as many.
  EXPECT_EQ(report.windows.at("train"), 7);
  EXPECT_EQ(report.windows.at("val"), 2);

  const DatasetCache cache = DatasetCache::open(cache_dir);
  cache.verify();
  EXPECT_EQ(cache.dancer_counts("train"), (std::vector<int64_t>{2, 3}));
  const auto windows = cache.windows_with_dancers("train", 2);
  ASSERT_EQ(windows.size(), 4u);
  const WindowBatch batch = cache.batch("train", windows);
  ASSERT_EQ(batch.motion.sizes(), (std::vector<int64_t>{4, 2, 30, 151}));
  ASSERT_EQ(batch.music.sizes(), (std::vector<int64_t>{4, 30, 35}));

  const GroupSequence s1 = read_sequence((data / "motions_smpl" / "s1.pkl").string(), "s1");
  const audio::Audio music = audio::decode_file((data / "musics" / "s1.wav").string());
  // Encoded over the whole sequence, so a window's last contact sees the frame after it.
  const auto encoded = motion::encode_motion(s1.motion).to(torch::kFloat32);
  for (int64_t k = 0; k < 4; ++k) {
    EXPECT_TRUE(torch::allclose(batch.motion[k], encoded.narrow(1, 15 * k, 30), 1e-5, 1e-5)) << k;
    const audio::Matrix f = audio::slice_features(audio::slice_window(music, static_cast<size_t>(k), 1.0, 0.5),
                                                  audio::FeatureSet::kEdge35);
    const auto expected = torch::tensor(std::vector<double>(f.data.begin(), f.data.begin() + 30 * 35), torch::kFloat64).view({30, 35});
    EXPECT_TRUE(torch::allclose(batch.music[k].to(torch::kFloat64), expected, 1e-6, 1e-6)) << k;
  }
}

TEST(Prepare, NormalizerIsFittedOnTheTrainingSplitOnly) {
  TempDir data("norm"), work("normcache");
  write_three_sequences(data);
  const std::string cache_dir = (work / "cache").string();
  prepare_dataset(data.str(), cache_dir, one_second_windows());
  const DatasetCache cache = DatasetCache::open(cache_dir);
  std::vector<torch::Tensor> rows;
  for (size_t i = 0; i < cache.split("train").sequences.size(); ++i) {
    rows.push_back(cache.sequence_motion("train", i).reshape({-1, 151}));
  }
  const auto train = torch::cat(rows).to(torch::kFloat64);
  const auto normalized = cache.normalizer().normalize(train);
  const auto varying = (train.amax(0) - train.amin(0)) > 1e-4;
  EXPECT_TRUE(torch::allclose(normalized.amin(0).masked_select(varying), torch::tensor(-1.0, torch::kFloat64), 0, 1e-9));
  EXPECT_TRUE(torch::allclose(normalized.amax(0).masked_select(varying), torch::tensor(1.0, torch::kFloat64), 0, 1e-9));
  // Fitted on train alone: the same as fitting those rows directly, and not what val would add.
  const auto val = cache.sequence_motion("val", 0).reshape({-1, 151}).to(torch::kFloat64);
  const auto probe = torch::cat({train, val});
  EXPECT_TRUE(torch::allclose(cache.normalizer().normalize(probe), motion::Normalizer::fit(train).normalize(probe)));
  EXPECT_FALSE(torch::allclose(cache.normalizer().normalize(probe), motion::Normalizer::fit(probe).normalize(probe)));
}

TEST(Prepare, AnUpToDateCacheIsKeptAndAStaleOneRebuilt) {
  TempDir data("stale"), work("stalecache");
  write_three_sequences(data);
  const std::string cache_dir = (work / "cache").string();
  const PrepareOptions options = one_second_windows();
  prepare_dataset(data.str(), cache_dir, options);
  const auto before = DatasetCache::open(cache_dir).batch("train", {4});  // s2's first window
  EXPECT_TRUE(prepare_dataset(data.str(), cache_dir, options).up_to_date);

  testing::write_motion_pickle(data / "motions_smpl" / "s2.pkl", testing::yup_motion(3, 60, 5.0));
  fs::last_write_time(data / "motions_smpl" / "s2.pkl", fs::file_time_type::clock::now() + std::chrono::seconds(5));
  const PrepareReport rebuilt = prepare_dataset(data.str(), cache_dir, options);
  EXPECT_FALSE(rebuilt.up_to_date);
  const auto after = DatasetCache::open(cache_dir).batch("train", {4});
  EXPECT_FALSE(torch::allclose(before.motion, after.motion));
  EXPECT_FALSE(fs::exists(cache_dir + ".partial"));

  PrepareOptions other_window = options;
  other_window.cache.window = 45;
  EXPECT_FALSE(prepare_dataset(data.str(), cache_dir, other_window).up_to_date);
  EXPECT_EQ(DatasetCache::open(cache_dir).manifest().options.window, 45);
}

TEST(Prepare, AFailedRunLeavesNoCacheAndTheNextRunResumes) {
  TempDir data("resume"), work("resumecache");
  write_three_sequences(data);
  fs::remove(data / "musics" / "s3.wav");
  const std::string cache_dir = (work / "cache").string();
  const std::string message = error_of([&] { prepare_dataset(data.str(), cache_dir, one_second_windows()); });
  EXPECT_NE(message.find("no music file for sequence s3"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(cache_dir));

  testing::write_click_wav(data / "musics" / "s3.wav", 50 / 30.0);
  const PrepareReport report = prepare_dataset(data.str(), cache_dir, one_second_windows());
  EXPECT_EQ(report.resumed, 2u);  // s1 and s2 were done before the failure
  EXPECT_EQ(report.windows.at("val"), 2);
}

TEST(Prepare, BadSequencesFailNamingThemOrAreSkippedOnRequest) {
  TempDir data("badseq"), work("badcache");
  write_three_sequences(data);
  testing::write_click_wav(data / "musics" / "s2.wav", 4.0);  // motion lasts 2 s
  const std::string cache_dir = (work / "cache").string();
  PrepareOptions options = one_second_windows();
  const std::string message = error_of([&] { prepare_dataset(data.str(), cache_dir, options); });
  EXPECT_NE(message.find("s2.wav: music lasts 4"), std::string::npos) << message;

  options.skip_bad = true;
  const PrepareReport report = prepare_dataset(data.str(), cache_dir, options);
  ASSERT_EQ(report.skipped.size(), 1u);
  EXPECT_EQ(report.skipped[0].first, "s2");
  EXPECT_EQ(report.windows.at("train"), 4);
  EXPECT_EQ(DatasetCache::open(cache_dir).manifest().skipped.size(), 1u);
}

TEST(Prepare, DancerCountsOutsideTheRequestAreLeftOut) {
  TempDir data("filter"), work("filtercache");
  write_three_sequences(data);
  PrepareOptions options = one_second_windows();
  options.cache.dancer_counts = {3};
  const std::string cache_dir = (work / "cache").string();
  const PrepareReport report = prepare_dataset(data.str(), cache_dir, options);
  EXPECT_EQ(report.filtered, 2u);
  EXPECT_EQ(report.windows.at("train"), 3);
  EXPECT_EQ(DatasetCache::open(cache_dir).dancer_counts("train"), std::vector<int64_t>{3});
}

TEST(Prepare, PadToPadsSmallerGroupsWithMaskedCopiesOfTheirFirstDancer) {
  TempDir data("pad"), work("padcache");
  write_three_sequences(data);  // train: s1 (2 dancers, 4 windows), s2 (3, 3); val: s3 (2, 2)
  PrepareOptions options = one_second_windows();
  options.cache.pad_to = 3;
  const std::string cache_dir = (work / "cache").string();
  const PrepareReport report = prepare_dataset(data.str(), cache_dir, options);
  EXPECT_EQ(report.sequences, 3u);
  EXPECT_TRUE(report.skipped.empty());
  EXPECT_EQ(report.windows.at("train"), 7);
  EXPECT_EQ(report.windows.at("val"), 2);

  const DatasetCache cache = DatasetCache::open(cache_dir);
  cache.verify();
  EXPECT_EQ(cache.manifest().options.pad_to, 3);
  EXPECT_EQ(cache.dancer_counts("train"), std::vector<int64_t>{3});  // one batch shape for every window
  EXPECT_EQ(cache.dancer_counts("val"), std::vector<int64_t>{3});
  const auto windows = cache.windows_with_dancers("train", 3);
  ASSERT_EQ(windows.size(), 7u);
  const WindowBatch batch = cache.batch("train", windows);
  ASSERT_EQ(batch.motion.sizes(), (std::vector<int64_t>{7, 3, 30, 151}));
  ASSERT_EQ(batch.present.sizes(), (std::vector<int64_t>{7, 3}));
  const auto s1_mask = torch::tensor({true, true, false}), s2_mask = torch::tensor({true, true, true});
  for (int64_t k = 0; k < 7; ++k) EXPECT_TRUE(torch::equal(batch.present[k], k < 4 ? s1_mask : s2_mask)) << k;
  EXPECT_EQ(cache.split("train").sequences[0].present, (std::vector<bool>{true, true, false}));

  // Real dancers as without padding; the padding dancer is dancer 0 again.
  const GroupSequence s1 = read_sequence((data / "motions_smpl" / "s1.pkl").string(), "s1");
  const auto encoded = motion::encode_motion(s1.motion).to(torch::kFloat32);
  for (int64_t k = 0; k < 4; ++k) {
    EXPECT_TRUE(torch::allclose(batch.motion[k].narrow(0, 0, 2), encoded.narrow(1, 15 * k, 30), 1e-5, 1e-5)) << k;
    EXPECT_TRUE(torch::equal(batch.motion[k][2], batch.motion[k][0])) << k;
  }
  // Whole sequences (what evaluation reads) hold the real dancers only, and the normalizer is
  // the one fitted on them.
  EXPECT_EQ(cache.sequence_motion("train", 0).size(0), 2);
  EXPECT_EQ(cache.sequence_motion("val", 0).size(0), 2);
  const auto train = torch::cat({cache.sequence_motion("train", 0).reshape({-1, 151}),
                                 cache.sequence_motion("train", 1).reshape({-1, 151})})
                         .to(torch::kFloat64);
  EXPECT_TRUE(torch::allclose(cache.normalizer().normalize(train), motion::Normalizer::fit(train).normalize(train)));

  EXPECT_TRUE(prepare_dataset(data.str(), cache_dir, options).up_to_date);
  options.cache.pad_to = 4;  // another padding is another cache
  EXPECT_FALSE(prepare_dataset(data.str(), cache_dir, options).up_to_date);
  EXPECT_EQ(DatasetCache::open(cache_dir).dancer_counts("train"), std::vector<int64_t>{4});
}

TEST(Prepare, SequencesWithMoreDancersThanPadToAreSkippedWithTheReason) {
  TempDir data("padskip"), work("padskipcache");
  write_three_sequences(data);
  PrepareOptions options = one_second_windows();
  options.cache.pad_to = 2;
  const std::string cache_dir = (work / "cache").string();
  const PrepareReport report = prepare_dataset(data.str(), cache_dir, options);
  ASSERT_EQ(report.skipped.size(), 1u);
  EXPECT_EQ(report.skipped[0].first, "s2");
  EXPECT_EQ(report.skipped[0].second, "3 dancers, more than the 2 it is padded to (--pad-to)");
  EXPECT_EQ(report.sequences, 2u);
  EXPECT_EQ(report.windows.at("train"), 4);
  const DatasetCache cache = DatasetCache::open(cache_dir);
  EXPECT_EQ(cache.manifest().skipped, report.skipped);
  EXPECT_TRUE(cache.batch("train", {0}).present.all().item<bool>()) << "2 dancers padded to 2: no padding";
}

TEST(Prepare, PaddingOptionsThatCannotWorkAreClearErrors) {
  TempDir data("padbad"), work("padbadcache");
  write_three_sequences(data);
  const std::string cache_dir = (work / "cache").string();
  PrepareOptions options = one_second_windows();
  options.cache.pad_to = -1;
  EXPECT_NE(error_of([&] { prepare_dataset(data.str(), cache_dir, options); }).find("pad_to must be a dancer count"),
            std::string::npos);
  options.cache.pad_to = 2;
  options.cache.dancer_counts = {2, 3};
  EXPECT_NE(error_of([&] { prepare_dataset(data.str(), cache_dir, options); })
                .find("dancer count 3 is kept but cannot be padded to 2 dancers"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(cache_dir));
}

TEST(Prepare, OfficialFeaturesArePackedTwoToOne) {
  TempDir data("bailando"), work("bailandocache");
  testing::write_sequence(data / "", "s", 2, 45);
  PrepareOptions options = one_second_windows();
  options.cache.features = audio::FeatureSet::kBailando438;
  const std::string cache_dir = (work / "cache").string();
  prepare_dataset(data.str(), cache_dir, options);
  const DatasetCache cache = DatasetCache::open(cache_dir);
  EXPECT_EQ(cache.batch("all", {0, 1}).music.sizes(), (std::vector<int64_t>{2, 30, 876}));
}

TEST(Cache, StaleVersionsAndDamagedFilesAreRefused) {
  TempDir data("damage"), work("damagecache");
  write_three_sequences(data);
  const std::string cache_dir = (work / "cache").string();
  prepare_dataset(data.str(), cache_dir, one_second_windows());
  const auto manifest = work / "cache" / "manifest.json";
  std::string text = testing::read_text(manifest);
  const std::string version = "\"version\": " + std::to_string(kCacheFormatVersion);
  ASSERT_NE(text.find(version), std::string::npos);
  std::string old = text;
  old.replace(old.find(version), version.size(), "\"version\": 1");  // before dancer masks
  std::ofstream(manifest) << old;
  const std::string stale = error_of([&] { DatasetCache::open(cache_dir); });
  EXPECT_NE(stale.find("cache format version 1"), std::string::npos) << stale;
  EXPECT_NE(stale.find("re-run `troupe data prepare`"), std::string::npos) << stale;
  std::ofstream(manifest) << text;

  const auto motion_file = work / "cache" / "train.motion.f32";
  std::string bytes = testing::read_text(motion_file);
  bytes[100] = static_cast<char>(bytes[100] ^ 0x40);
  std::ofstream(motion_file, std::ios::binary) << bytes;
  const DatasetCache flipped = DatasetCache::open(cache_dir);
  EXPECT_NE(error_of([&] { flipped.verify(); }).find("checksum differs"), std::string::npos);
  std::ofstream(motion_file, std::ios::binary) << bytes.substr(0, 64);
  EXPECT_NE(error_of([&] { DatasetCache::open(cache_dir); }).find("the cache is damaged"), std::string::npos);
}

TEST(Cache, ANonCacheFolderIsNeverReplaced) {
  TempDir data("precious"), work("precious_out");
  write_three_sequences(data);
  std::ofstream(work / "notes.txt") << "mine";
  EXPECT_NE(error_of([&] { prepare_dataset(data.str(), work.str(), one_second_windows()); }).find("not a Troupe dataset cache"),
            std::string::npos);
  EXPECT_TRUE(fs::exists(work / "notes.txt"));
}

}  // namespace
}  // namespace troupe::data
