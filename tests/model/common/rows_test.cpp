// Per-row layers by chunks of rows (model/common/rows.h) against the layer on all rows at once.
#include <ATen/Parallel.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <atomic>
#include <mutex>
#include <set>

#include "common/threads.h"
#include "model/common/rows.h"

namespace troupe::model {
namespace {

using Threads = testing::ThreadCount;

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

// The calls map_batch_per_thread makes: (first, size) of each, and whether each ran with
// gradients off inside a parallel region (its operations on its own thread).
struct BatchCalls {
  std::set<std::pair<int64_t, int64_t>> ranges;
  bool every_call_without_gradients_in_parallel = true;
};

BatchCalls batch_calls(int64_t count, const torch::Device& device = torch::kCPU) {
  BatchCalls calls;
  std::mutex mutex;
  const auto x = torch::arange(count);
  const auto y = map_batch_per_thread(device, count, [&](int64_t first, int64_t size) {
    const std::lock_guard<std::mutex> lock(mutex);
    calls.ranges.insert({first, size});
    calls.every_call_without_gradients_in_parallel &=
        !torch::GradMode::is_enabled() && at::in_parallel_region();
    return x.narrow(0, first, size) * 10;
  });
  EXPECT_TRUE(torch::equal(y, x * 10)) << "the shares come back in the batch's order";
  return calls;
}

using Ranges = std::set<std::pair<int64_t, int64_t>>;

TEST(BatchPerThread, OneEqualShareOfTheSamplesPerThread) {
  const torch::NoGradGuard no_grad;
  {
    const Threads guard(2);
    const auto calls = batch_calls(4);
    EXPECT_EQ(calls.ranges, (Ranges{{0, 2}, {2, 2}}));
    // Grad mode is per thread: the second thread must not build autograd graphs.
    EXPECT_TRUE(calls.every_call_without_gradients_in_parallel);
  }
  const Threads guard(4);
  EXPECT_EQ(batch_calls(4).ranges, (Ranges{{0, 1}, {1, 1}, {2, 1}, {3, 1}}));
}

// A split that would leave a thread idle, or one with gradients, keeps the batch whole: libtorch's
// own threading of its operations is then the better use of the threads.
TEST(BatchPerThread, WholeBatchWhereASplitWouldIdleAThread) {
  const Ranges whole{{0, 2}};
  {
    const Threads guard(2);
    EXPECT_EQ(batch_calls(2).ranges, whole);  // grad mode is on
    const torch::NoGradGuard no_grad;
    EXPECT_EQ(batch_calls(3).ranges, (Ranges{{0, 3}}));
  }
  const torch::NoGradGuard no_grad;
  const Threads guard(4);
  EXPECT_EQ(batch_calls(2).ranges, whole);
}

}  // namespace
}  // namespace troupe::model
