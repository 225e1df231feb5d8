#include "model/tcdiff/multi_dancer_transformer.h"

#include "model/common/rows.h"
#include "model/dancer_mask.h"

namespace troupe::tcdiff {
namespace nn = torch::nn;

MultiDancerTransformerImpl::MultiDancerTransformerImpl(const TcdiffConfig& config) : head_dim_(config.head_dim()) {
  blocks_ = register_module("blocks", nn::ModuleList());
  for (int64_t i = 0; i < config.layers; ++i)
    blocks_->push_back(DecoderBlock(config.latent_dim, config.heads, config.ff_dim, config.dropout));
  output_projection_ = register_module("output_projection", nn::Linear(config.latent_dim, config.frame_dim));
  if (config.use_footwork_adaptor) footwork_adaptor_ = register_module("footwork_adaptor", FootworkAdaptor(config));
}

torch::Tensor MultiDancerTransformerImpl::forward(const torch::Tensor& tokens, const torch::Tensor& memory,
                                                  const torch::Tensor& time, const torch::Tensor& music,
                                                  const torch::Tensor& trajectory, const torch::Tensor& present,
                                                  const std::vector<KeysValues>* memory_prefix) {
  const int64_t B = tokens.size(0), C = tokens.size(1), S = tokens.size(2), d = tokens.size(3);
  // Frame-major sequence of all dancers' tokens; a token's rotary position is its frame, so
  // attention sees time distances and the same frame of every dancer at distance 0.
  auto x = tokens.permute({0, 2, 1, 3}).reshape({B, S * C, d});
  const auto device = tokens.device();
  const auto rotary_x = Rotary::at_positions(torch::arange(S, device).repeat_interleave(C), head_dim_);
  const int64_t first_memory_row = memory_prefix != nullptr ? memory_prefix->front().k.size(2) : 0;
  const auto rotary_memory =
      Rotary::at_positions(torch::arange(first_memory_row, first_memory_row + memory.size(1), device), head_dim_);
  // Per key token s*C + c: dancer c's bias, (B, C) -> (B, S*C).
  auto key_bias = model::absent_key_bias(present, x.options());
  if (key_bias.defined()) key_bias = key_bias.unsqueeze(1).expand({B, S, C}).reshape({B, S * C});
  const int64_t rows = time.size(0);  // B, or G B for tokens shared by G condition groups
  torch::Tensor shared_attended;      // the first block's self-attention, run once for shared tokens
  if (x.size(0) != rows) {
    shared_attended = repeat_batch(block(0)->self_attended(x, rotary_x, key_bias), rows);
    x = repeat_batch(x, rows);
    if (key_bias.defined()) key_bias = repeat_batch(key_bias, rows);
  }
  const auto trajectories = repeat_batch(trajectory, rows);
  // From here on every operation works on each row alone.
  const auto rows_from = [&](int64_t begin, int64_t count) {  // -> x0 of the rows (count, C, S, 151)
    const auto part = [&](const torch::Tensor& t) { return t.defined() ? t.narrow(0, begin, count) : t; };
    const auto part_memory = part(memory), part_time = part(time), part_key_bias = part(key_bias);
    auto h = part(x);
    for (size_t i = 0; i < blocks_->size(); ++i) {
      const auto prefix = memory_prefix != nullptr ? (*memory_prefix)[i].rows(begin, count) : KeysValues{};
      const auto* part_prefix = memory_prefix != nullptr ? &prefix : nullptr;
      h = i == 0 && shared_attended.defined()
              ? block(0)->conditioned(h, part(shared_attended), part_memory, part_time, rotary_x, rotary_memory,
                                      part_prefix)
              : block(i)->forward(h, part_memory, part_time, rotary_x, rotary_memory, part_key_bias, part_prefix);
    }
    const auto raw = output_projection_(h).reshape({count, S, C, -1}).permute({0, 2, 1, 3});  // r
    if (!footwork_adaptor_) return raw;
    return footwork_adaptor_(raw, part_time, part(music), part(trajectories));
  };
  return model::map_batch_per_thread(x.device(), rows, rows_from);
}

DecoderBlockImpl* MultiDancerTransformerImpl::block(size_t i) { return blocks_[i]->as<DecoderBlockImpl>(); }

std::vector<KeysValues> MultiDancerTransformerImpl::cross_keys_values(const torch::Tensor& memory) {
  const auto rotary_memory = Rotary::at_positions(torch::arange(memory.size(1), memory.device()), head_dim_);
  std::vector<KeysValues> per_block;
  for (const auto& block : *blocks_) {
    per_block.push_back(block->as<DecoderBlockImpl>()->cross_keys_values(memory, rotary_memory));
  }
  return per_block;
}

}  // namespace troupe::tcdiff
