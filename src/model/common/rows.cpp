#include "model/common/rows.h"

#include <ATen/Parallel.h>

#include <vector>

namespace troupe::model {

namespace {
// Below this many rows per thread a chunk's work is too small to pay for the split.
constexpr int64_t kMinRowsPerChunk = 32;
}  // namespace

torch::Tensor map_row_chunks(const torch::Tensor& rows,
                             const std::function<torch::Tensor(const torch::Tensor&)>& layer) {
  return map_row_chunks(rows, rows, [&](const torch::Tensor& chunk, const torch::Tensor&) { return layer(chunk); });
}

torch::Tensor map_row_chunks(const torch::Tensor& rows, const torch::Tensor& more_rows,
                             const std::function<torch::Tensor(const torch::Tensor&, const torch::Tensor&)>& layer) {
  TORCH_CHECK(more_rows.size(0) == rows.size(0), "map_row_chunks: inputs of ", rows.size(0), " and ",
              more_rows.size(0), " rows");
  const int64_t count = rows.size(0);
  const int64_t chunks = std::min<int64_t>(at::get_num_threads(), count / kMinRowsPerChunk);
  if (torch::GradMode::is_enabled() || !rows.device().is_cpu() || chunks < 2 || at::in_parallel_region()) {
    return layer(rows, more_rows);
  }
  std::vector<torch::Tensor> outputs(static_cast<size_t>(chunks));
  const int64_t per_chunk = (count + chunks - 1) / chunks;
  // Inside the parallel region libtorch and OpenBLAS run each chunk's operations on its thread.
  at::parallel_for(0, chunks, 1, [&](int64_t begin, int64_t end) {
    const torch::NoGradGuard no_grad;  // grad mode is thread-local
    for (int64_t chunk = begin; chunk < end; ++chunk) {
      const int64_t first = chunk * per_chunk, size = std::min(per_chunk, count - first);
      outputs[static_cast<size_t>(chunk)] = layer(rows.narrow(0, first, size), more_rows.narrow(0, first, size));
    }
  });
  return torch::cat(outputs);
}

}  // namespace troupe::model
