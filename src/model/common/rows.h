#pragma once
// Per-row layers (linear layers and MLPs of them) applied to (..., F) tensors as (rows, F)
// matrices.
//   * libtorch 1.13 runs a linear layer on a 3-d input as a matmul followed by a separate pass
//     adding the bias; on a 2-d input it makes one addmm, which adds the bias inside the product.
//   * In inference on the CPU, the rows are split into one chunk per thread, and each thread runs
//     the whole layer on its chunk. At the DBN's sizes (500 tokens of width 64), OpenBLAS's own
//     threading of one product is slower than one thread, and the elementwise operations between
//     the products (biases, GELU) are too small for libtorch to spread over threads at all.
// The same split at the scale of whole samples: map_batch_per_thread, below.
#include <torch/torch.h>

#include <functional>

namespace troupe::model {

// rows (R, F) -> layer(rows) (R, F'), by chunks of rows in parallel where that applies (above).
// layer runs on several threads at once: it must be deterministic (no dropout, which draws from
// libtorch's generator).
torch::Tensor map_row_chunks(const torch::Tensor& rows,
                             const std::function<torch::Tensor(const torch::Tensor&)>& layer);
// The same for a layer of two row-aligned inputs, rows (R, F) and more_rows (R, G): each call
// gets the same rows of both.
torch::Tensor map_row_chunks(const torch::Tensor& rows, const torch::Tensor& more_rows,
                             const std::function<torch::Tensor(const torch::Tensor&, const torch::Tensor&)>& layer);

// part(first, size) -> its samples' outputs (size, ...), for a part that works on each of a
// batch's samples alone; returns part(0, count), computed on the CPU in inference as one equal
// share of the samples per thread, each thread running its whole part (all its operations
// single-threaded), where the batch splits evenly over the threads, and otherwise in one call.
// For parts of products big enough that libtorch's own threading of them already keeps every
// thread busy (a denoiser's 750 tokens x 512 per sample): a split must leave no thread idle.
// What it saves is the work between the products, which a thread then does for its own samples
// instead of the other threads waiting while it hands out one small operation after another.
torch::Tensor map_batch_per_thread(const torch::Device& device, int64_t count,
                                   const std::function<torch::Tensor(int64_t first, int64_t size)>& part);

// layer: a module holder whose forward maps (rows, F) -> (rows, F'). Returns (..., F').
template <typename Layer>
torch::Tensor apply_to_rows(Layer& layer, const torch::Tensor& x) {
  auto sizes = x.sizes().vec();
  const auto y =
      map_row_chunks(x.reshape({-1, sizes.back()}), [&](const torch::Tensor& rows) { return layer->forward(rows); });
  sizes.back() = y.size(-1);
  return y.view(sizes);
}

}  // namespace troupe::model
