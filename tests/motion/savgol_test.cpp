#include "motion/savgol.h"

#include "core/error.h"
#include "core/npy.h"
#include "test_util.h"

namespace troupe::motion {
namespace {
using testing::expect_close;

torch::Tensor load(const std::string& name) {
  const NpyArray a = read_npy(std::string(TROUPE_TEST_DATA) + "/savgol/" + name);
  return torch::tensor(a.data, torch::kFloat64);
}

TEST(Savgol, ExactOnPolynomialsUpToTheOrder) {
  const auto t = torch::linspace(-2, 3, 40, torch::kFloat64);
  const auto cubic = 0.5 * t.pow(3) - t.pow(2) + 2 * t - 1;
  expect_close(savgol_filter(cubic, 11, 3), cubic, 1e-10, "cubic, order 3");
  expect_close(savgol_filter(cubic, 9, 4), cubic, 1e-10, "cubic, order 4");
  const auto line = 3 * t + 1;
  expect_close(savgol_filter(line, 21, 1), line, 1e-10, "straight line stays straight");
}

TEST(Savgol, MatchesScipyReference) {
  const auto input = load("input.npy");
  for (auto [window, order] : std::vector<std::pair<int, int>>{{21, 3}, {5, 2}, {11, 4}, {7, 0}, {3, 1}}) {
    const auto expected = load("savgol_w" + std::to_string(window) + "_p" + std::to_string(order) + ".npy");
    expect_close(savgol_filter(input, window, order), expected, 1e-12,
                 "window " + std::to_string(window) + " order " + std::to_string(order));
  }
}

TEST(Savgol, SmoothsAlongTheChosenDimension) {
  const auto input = load("input.npy");
  const auto expected = load("savgol_w21_p3.npy");
  // (dancers=2, T=64, xy=2) trajectories smoothed along time.
  const auto trajectories = input.reshape({1, 64, 1}).expand({2, 64, 2}).contiguous();
  const auto smoothed = savgol_filter(trajectories, 21, 3, 1);
  ASSERT_EQ(smoothed.sizes(), trajectories.sizes());
  expect_close(smoothed[1].select(-1, 0), expected, 1e-12);
  expect_close(savgol_filter(trajectories.to(torch::kFloat32), 21, 3, 1)[0].select(-1, 1),
               expected.to(torch::kFloat32), 1e-5, "float32");
}

TEST(Savgol, RejectsBadParameters) {
  const auto x = torch::zeros({30}, torch::kFloat64);
  EXPECT_THROW(savgol_filter(x, 4, 2), Error);
  EXPECT_THROW(savgol_filter(x, 5, 5), Error);
  EXPECT_THROW(savgol_filter(x, 31, 3), Error);
}

}  // namespace
}  // namespace troupe::motion
