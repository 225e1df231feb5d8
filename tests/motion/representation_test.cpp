#include "motion/representation.h"

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "motion/blocks.h"
#include "motion/normalizer.h"
#include "motion/rotations.h"
#include "motion/skeleton.h"
#include "test_util.h"

namespace troupe::motion {
namespace {
using testing::expect_close;
using torch::indexing::Slice;

SmplMotion random_motion(int64_t dancers, int64_t frames, int seed) {
  torch::manual_seed(seed);
  const auto axis = torch::nn::functional::normalize(torch::randn({dancers, frames, 24, 3}, torch::kFloat64),
                                                     torch::nn::functional::NormalizeFuncOptions().dim(-1));
  return {axis * torch::rand({dancers, frames, 24, 1}, torch::kFloat64) * 3.0,
          torch::randn({dancers, frames, 3}, torch::kFloat64)};
}

TEST(Representation, LayoutIsContactsRootThen6d) {
  const auto m = random_motion(2, 6, 1);
  const auto x = encode_motion(m);
  ASSERT_EQ(x.sizes(), (std::vector<int64_t>{2, 6, 151}));
  expect_close(x.index({"...", Slice(4, 7)}), m.trans, 0.0, "root");
  expect_close(x.index({"...", Slice(7, 13)}), matrix_to_rot6d(axis_angle_to_matrix(m.poses.select(-2, 0))), 1e-12,
               "global orientation 6D");
  const auto contacts = x.index({"...", Slice(0, 4)});
  EXPECT_TRUE(((contacts == 0) | (contacts == 1)).all().item<bool>());
}

TEST(Representation, EncodeDecodeRoundTrip) {
  const auto m = random_motion(3, 20, 2);
  const auto decoded = decode_motion(encode_motion(m));
  expect_close(decoded.motion.trans, m.trans, 0.0, "trans");
  expect_close(decoded.motion.poses, m.poses, 1e-9, "poses");
  expect_close(decoded.contacts, encode_motion(m).index({"...", Slice(0, 4)}), 0.0, "contacts");
}

TEST(Representation, DecodeOrthonormalizesNoisy6d) {
  const auto x = encode_motion(random_motion(1, 4, 3));
  const auto noisy = x + 0.05 * torch::randn_like(x);
  const auto R = axis_angle_to_matrix(decode_motion(noisy).motion.poses);
  expect_close(torch::matmul(R, R.transpose(-1, -2)), torch::eye(3, torch::kFloat64).expand_as(R), 1e-9);
}

// A song's worth of frames is decoded a block at a time (motion/blocks.h): the same poses as
// converting every frame at once, across block boundaries and in the last, partial block.
TEST(Representation, LongMotionsDecodeAsIfAllAtOnce) {
  const auto x = encode_motion(random_motion(2, kFrameBlock + 700, 5));  // 2 dancers: 3 blocks
  const auto rot6d = x.index({"...", Slice(kRot6dBegin, kRot6dEnd)}).reshape({2, kFrameBlock + 700, kSmplJoints, 6});
  expect_close(decode_motion(x).motion.poses, matrix_to_axis_angle(rot6d_to_matrix(rot6d)), 1e-12, "poses");
  EXPECT_EQ(decode_motion(x.narrow(1, 0, 0)).motion.poses.sizes(), torch::IntArrayRef({2, 0, kSmplJoints, 3}));
}

TEST(Normalizer, MapsTrainingRangeToMinusOneOneAndInverts) {
  torch::manual_seed(4);
  auto data = torch::randn({50, 7, 5}, torch::kFloat64) * 3 + 2;
  data.index_put_({"...", 2}, 4.25);  // a constant feature
  const auto n = Normalizer::fit(data);
  const auto z = n.normalize(data);
  const auto flat = z.reshape({-1, 5});
  expect_close(std::get<0>(flat.min(0)).index({torch::tensor({0, 1, 3, 4})}), -torch::ones({4}, torch::kFloat64),
               1e-12, "min -> -1");
  expect_close(std::get<0>(flat.max(0)).index({torch::tensor({0, 1, 3, 4})}), torch::ones({4}, torch::kFloat64),
               1e-12, "max -> 1");
  EXPECT_TRUE((flat.select(1, 2) == -1).all().item<bool>()) << "constant feature maps to -1";
  auto expected = data.clone();
  expect_close(n.unnormalize(z).index({"...", torch::tensor({0, 1, 3, 4})}),
               expected.index({"...", torch::tensor({0, 1, 3, 4})}), 1e-12, "inverse");
  // Values outside the training range are clipped, as sklearn's clip=True does.
  EXPECT_EQ(n.normalize(data.max() + 100).max().item<double>(), 1.0);
}

TEST(Normalizer, StreamingStatsEqualOneFit) {
  torch::manual_seed(5);
  const auto a = torch::randn({30, 6}, torch::kFloat64), b = torch::randn({12, 6}, torch::kFloat64) * 4;
  MinMaxStats stats;
  stats.add(a);
  stats.add(b);
  const auto probe = torch::randn({9, 6}, torch::kFloat64);
  expect_close(Normalizer(stats).normalize(probe), Normalizer::fit(torch::cat({a, b})).normalize(probe), 0.0);
}

TEST(Normalizer, SaveLoadRoundTripAndTruncatedFileIsAnError) {
  const auto n = Normalizer::fit(torch::randn({40, 151}, torch::kFloat64));
  const auto path = (std::filesystem::temp_directory_path() / "troupe_normalizer_test.pt").string();
  n.save(path);
  const auto loaded = Normalizer::load(path);
  const auto probe = torch::randn({3, 151}, torch::kFloat32);
  expect_close(loaded.normalize(probe), n.normalize(probe), 0.0);

  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  try {
    Normalizer::load(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace troupe::motion
