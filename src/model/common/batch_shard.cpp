#include "model/common/batch_shard.h"

#include "core/error.h"

namespace troupe::model {
namespace {

thread_local const BatchShard* declared = nullptr;

std::vector<int64_t> with_batch(int64_t batch, const std::vector<int64_t>& sample_shape) {
  std::vector<int64_t> shape{batch};
  shape.insert(shape.end(), sample_shape.begin(), sample_shape.end());
  return shape;
}

}  // namespace

BatchShard BatchShard::of_rank(int64_t global, int rank, int world) {
  if (world < 1 || rank < 0 || rank >= world) throw Error("process rank " + std::to_string(rank) + " of " + std::to_string(world) + " processes");
  if (global % world != 0)
    throw Error("a batch of " + std::to_string(global) + " does not split evenly over " + std::to_string(world) +
                " processes: choose a --batch that is a multiple of the process count");
  const int64_t count = global / world;
  return {rank * count, count, global};
}

torch::Tensor BatchShard::randn(const std::vector<int64_t>& sample_shape, const torch::TensorOptions& options) const {
  return rows(torch::randn(with_batch(global, sample_shape), options));
}

torch::Tensor BatchShard::rand(const std::vector<int64_t>& sample_shape, const torch::TensorOptions& options) const {
  return rows(torch::rand(with_batch(global, sample_shape), options));
}

torch::Tensor BatchShard::randint(int64_t high, const std::vector<int64_t>& sample_shape,
                                  const torch::TensorOptions& options) const {
  return rows(torch::randint(high, with_batch(global, sample_shape), options));
}

int64_t BatchShard::first_element(int64_t rows, int64_t numel) const {
  if (begin == 0) return 0;
  TORCH_CHECK(rows > 0 && rows % count == 0, "a tensor of ", rows, " rows does not hold a shard of ", count, " samples");
  return begin * (numel / count);
}

ShardScope::ShardScope(const BatchShard& shard) : outer_(declared), shard_(shard) { declared = &shard_; }

ShardScope::~ShardScope() { declared = outer_; }

BatchShard current_shard(int64_t batch) {
  if (declared == nullptr) return BatchShard::whole(batch);
  TORCH_CHECK(declared->count == batch, "the declared shard has ", declared->count, " samples, the batch ", batch);
  return *declared;
}

int64_t shard_first_element(int64_t rows, int64_t numel) {
  return declared == nullptr ? 0 : declared->first_element(rows, numel);
}

}  // namespace troupe::model
