// Per-row layers by chunks of rows (model/common/rows.h) against the layer on all rows at once.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <atomic>

#include "model/common/rows.h"

namespace troupe::model {
namespace {

struct Threads {
  explicit Threads(int count) : before(torch::get_num_threads()) { torch::set_num_threads(count); }
  ~Threads() { torch::set_num_threads(before); }
  int before;
};

torch::nn::Sequential mlp() {
  torch::manual_seed(3);
  return torch::nn::Sequential(torch::nn::Linear(24, 40), torch::nn::GELU(), torch::nn::Linear(40, 8));
}

TEST(RowChunks, InferenceByChunksEqualsAllRowsAtOnce) {
  auto layer = mlp();
  const torch::NoGradGuard no_grad;
  for (int threads : {2, 3}) {
    const Threads guard(threads);
    for (int64_t rows : {1, 127, 128, 301}) {  // one chunk, and uneven last chunks
      const auto x = torch::randn({rows, 24});
      const auto expected = layer->forward(x);
      const auto y = map_row_chunks(x, [&](const torch::Tensor& chunk) { return layer->forward(chunk); });
      ASSERT_EQ(y.sizes(), expected.sizes());
      EXPECT_TRUE(torch::allclose(y, expected, 1e-5, 1e-6)) << threads << " threads, " << rows << " rows";
    }
  }
}

// The two-input form hands each call the same rows of both inputs.
TEST(RowChunks, TwoInputsArriveRowAligned) {
  const torch::NoGradGuard no_grad;
  const Threads guard(3);
  const auto a = torch::randn({301, 6}), b = torch::randn({301, 2});
  const auto y = map_row_chunks(a, b, [](const torch::Tensor& a_rows, const torch::Tensor& b_rows) {
    return torch::cat({a_rows * 2, b_rows}, 1);
  });
  EXPECT_TRUE(torch::equal(y, torch::cat({a * 2, b}, 1)));
  EXPECT_THROW(map_row_chunks(a, b.narrow(0, 0, 300), [](const torch::Tensor& x, const torch::Tensor&) { return x; }),
               c10::Error);
}

TEST(RowChunks, ChunksGoToSeveralThreadsOnlyInInference) {
  const Threads guard(2);
  const auto x = torch::randn({256, 4});
  const auto chunk_count = [&] {
    std::atomic<int> calls{0};
    map_row_chunks(x, [&](const torch::Tensor& chunk) {
      ++calls;
      return chunk * 2;
    });
    return calls.load();
  };
  EXPECT_EQ(chunk_count(), 1);  // grad mode is on: one call, so autograd sees plain operations
  const torch::NoGradGuard no_grad;
  EXPECT_EQ(chunk_count(), 2);
}

TEST(RowChunks, KeepsLeadingDimensions) {
  auto layer = mlp();
  const Threads guard(2);
  const torch::NoGradGuard no_grad;
  const auto x = torch::randn({2, 5, 30, 24});
  const auto y = apply_to_rows(layer, x);
  ASSERT_EQ(y.sizes(), (std::vector<int64_t>{2, 5, 30, 8}));
  EXPECT_TRUE(torch::allclose(y, layer->forward(x), 1e-5, 1e-6));
}

}  // namespace
}  // namespace troupe::model
