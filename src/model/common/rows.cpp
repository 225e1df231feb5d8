#include "model/common/rows.h"

#include <ATen/Parallel.h>
#include <ATen/ThreadLocalState.h>

#include <vector>

#include "model/common/ops.h"

namespace troupe::model {

namespace {
// Below this many rows per thread a chunk's work is too small to pay for the split.
constexpr int64_t kMinRowsPerChunk = 32;

// part over `chunks` consecutive ranges of rows covering [0, count), one task each, in parallel.
// Inside the parallel region libtorch, oneDNN and OpenBLAS run each task's operations on its thread.
torch::Tensor map_ranges(int64_t count, int64_t chunks,
                         const std::function<torch::Tensor(int64_t first, int64_t size)>& part) {
  if (chunks < 2) return part(0, count);
  std::vector<torch::Tensor> outputs(static_cast<size_t>(chunks));
  const int64_t per_chunk = (count + chunks - 1) / chunks;
  const at::ThreadLocalState caller_state;  // grad mode and the like are per thread
  at::parallel_for(0, chunks, 1, [&](int64_t begin, int64_t end) {
    const at::ThreadLocalStateGuard guard(caller_state);
    for (int64_t chunk = begin; chunk < end; ++chunk) {
      const int64_t first = chunk * per_chunk;
      outputs[static_cast<size_t>(chunk)] = part(first, std::min(per_chunk, count - first));
    }
  });
  return torch::cat(outputs);
}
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
  const int64_t chunks =
      ops::split_over_threads(rows.device()) ? std::min<int64_t>(at::get_num_threads(), count / kMinRowsPerChunk) : 1;
  return map_ranges(count, chunks, [&](int64_t first, int64_t size) {
    return layer(rows.narrow(0, first, size), more_rows.narrow(0, first, size));
  });
}

torch::Tensor map_batch_per_thread(const torch::Device& device, int64_t count,
                                   const std::function<torch::Tensor(int64_t first, int64_t size)>& part) {
  const int64_t threads = at::get_num_threads();
  const bool splits = ops::split_over_threads(device) && threads > 1 && count % threads == 0;
  return map_ranges(count, splits ? threads : 1, part);
}

}  // namespace troupe::model
