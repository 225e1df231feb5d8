#pragma once
// Data-parallel training splits each global batch into equal shards, one per process. Whatever a
// step draws at random per sample (diffusion noise and times, condition dropout, dropout masks)
// is drawn for the global batch in every process, from the same generator state, and cut to the
// process's shard, so a run's numbers do not depend on how many processes share it.
//
// Dropout draws deep inside the networks, which know nothing of processes: the training step
// declares its shard for the current thread (ShardScope), and model::Dropout and the attention
// kernels number their mask elements from the shard's first element in the global batch.
#include <torch/torch.h>

#include <cstdint>
#include <vector>

namespace troupe::model {

// Samples [begin, begin + count) of a global batch of `global` samples.
struct BatchShard {
  int64_t begin = 0, count = 0, global = 0;

  static BatchShard whole(int64_t batch) { return {0, batch, batch}; }
  // Rank `rank`'s shard of `global` samples over `world` processes; throws Error unless the
  // batch splits evenly.
  static BatchShard of_rank(int64_t global, int rank, int world);

  // global_rows (global, ...) -> this shard's (count, ...).
  torch::Tensor rows(const torch::Tensor& global_rows) const { return global_rows.narrow(0, begin, count); }
  template <class T>
  std::vector<T> rows(const std::vector<T>& global_rows) const {
    return {global_rows.begin() + begin, global_rows.begin() + begin + count};
  }

  // Draws for the global batch, then this shard's rows: sample_shape is one sample's shape.
  torch::Tensor randn(const std::vector<int64_t>& sample_shape, const torch::TensorOptions& options) const;
  torch::Tensor rand(const std::vector<int64_t>& sample_shape, const torch::TensorOptions& options) const;
  torch::Tensor randint(int64_t high, const std::vector<int64_t>& sample_shape,
                        const torch::TensorOptions& options) const;

  // The index, in the global batch's row-major order, of the first element of x, a tensor whose
  // leading dimension runs over this shard's samples (count of them, or a multiple of count for
  // samples folded with other dimensions, sample-major). 0 for a whole batch.
  int64_t first_element(int64_t rows, int64_t numel) const;  // of a tensor of `rows` x ... = numel elements
  int64_t first_element(const torch::Tensor& x) const { return first_element(x.size(0), x.numel()); }
};

// Declares the current thread's shard while it lives (scopes nest; the outer one returns after).
class ShardScope {
 public:
  explicit ShardScope(const BatchShard& shard);
  ~ShardScope();
  ShardScope(const ShardScope&) = delete;
  ShardScope& operator=(const ShardScope&) = delete;

 private:
  const BatchShard* outer_;
  BatchShard shard_;
};

// The shard declared on this thread, or the whole batch of `batch` samples when none is.
BatchShard current_shard(int64_t batch);
// The declared shard's first_element (0 when none is declared): where a dropout mask of such a
// tensor begins.
int64_t shard_first_element(int64_t rows, int64_t numel);
inline int64_t shard_first_element(const torch::Tensor& x) { return shard_first_element(x.size(0), x.numel()); }

}  // namespace troupe::model
