#pragma once
// Multi-Dancer Transformer (paper §3.3): decoder blocks over the tokens of all dancers and
// frames give the raw motion r (Eq. 5); the Footwork Adaptor turns it into x0 (Eq. 6-7).
#include <torch/torch.h>

#include <vector>

#include "model/tcdiff/config.h"
#include "model/tcdiff/footwork_adaptor.h"
#include "model/tcdiff/layers.h"

namespace troupe::tcdiff {

class MultiDancerTransformerImpl : public torch::nn::Module {
 public:
  explicit MultiDancerTransformerImpl(const TcdiffConfig& config);
  // tokens (B, C, S, d), memory (B, M, d), time (B, d), music (B, S, d),
  // trajectory (B, C, S, 2), present (B, C) bool or undefined -> x0 (B, C, S, 151).
  // Padding dancers' tokens are never keys of the self-attention; every other part works per
  // token, so a real dancer's output does not depend on the padding. memory_prefix: per block,
  // the cross-attention keys and values of memory rows that come before `memory`
  // (cross_keys_values), or null.
  // Shared by G groups of conditions (both guidance branches): tokens, trajectory and present
  // (B, ...), memory, time and music (G B, ...) -> (G B, C, S, 151). The first block's
  // self-attention, before any condition, then runs once (DecoderBlockImpl::self_attended).
  // Everything after it works on each of the G B rows alone, and in CPU inference runs one share
  // of the rows per thread where they split evenly (model::map_batch_per_thread), so that the
  // threads do not wait on each other for every small operation (docs/tcdiff_kernels.md,
  // "Guidance rows per thread").
  torch::Tensor forward(const torch::Tensor& tokens, const torch::Tensor& memory, const torch::Tensor& time,
                        const torch::Tensor& music, const torch::Tensor& trajectory, const torch::Tensor& present = {},
                        const std::vector<KeysValues>* memory_prefix = nullptr);
  // Per block, the cross-attention keys and values of memory rows (B, M, d) at positions 0..M-1.
  std::vector<KeysValues> cross_keys_values(const torch::Tensor& memory);

 private:
  DecoderBlockImpl* block(size_t i);
  int64_t head_dim_;
  torch::nn::ModuleList blocks_{nullptr};
  torch::nn::Linear output_projection_{nullptr};
  FootworkAdaptor footwork_adaptor_{nullptr};
};
TORCH_MODULE(MultiDancerTransformer);

}  // namespace troupe::tcdiff
