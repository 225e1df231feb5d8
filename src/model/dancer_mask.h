#pragma once
// Which dancers of a batch are real: a (B, C) bool mask, false for the padding dancers of a
// padded dataset cache (`troupe data prepare --pad-to`, data/cache.h) or of a padded sampling
// call. Padding must never influence a real dancer: losses average over real dancers only and
// attention never uses a padding dancer as a key.
//
// An undefined mask means every dancer is real. Every helper here then takes the unmasked path
// unchanged (and so does an all-true mask), so unpadded training computes exactly what it did
// before masks existed.
#include <torch/torch.h>

#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"

namespace troupe::model {

// Throws Error (prefixed by `what`) unless `present` is undefined or a (batch, dancers) bool
// mask with at least one real dancer per sample.
inline void check_present(const torch::Tensor& present, int64_t batch, int64_t dancers, const std::string& what) {
  if (!present.defined()) return;
  std::ostringstream problem;
  if (present.scalar_type() != torch::kBool || present.dim() != 2 || present.size(0) != batch ||
      present.size(1) != dancers) {
    problem << "the dancer mask must be (batch " << batch << ", dancers " << dancers << ") bool, got "
            << present.sizes() << " " << present.scalar_type();
  } else if (!present.any(1).all().item<bool>()) {
    problem << "every sample needs at least one real (unmasked) dancer";
  } else {
    return;
  }
  throw Error(what + ": " + problem.str());
}

// (batch, dancers) bool with the first `real` dancers present; undefined when all are real.
inline torch::Tensor first_present(int64_t batch, int64_t real, int64_t dancers) {
  if (real >= dancers) return {};
  return (torch::arange(dancers) < real).unsqueeze(0).expand({batch, dancers}).contiguous();
}

// True when `present` is undefined or all true.
inline bool everyone_present(const torch::Tensor& present) {
  return !present.defined() || present.all().item<bool>();
}

// present (B, C) viewed as (B, C, 1, ..., 1) to broadcast over values of `rank` dimensions.
inline torch::Tensor dancer_dims(const torch::Tensor& present, int64_t rank) {
  std::vector<int64_t> shape(static_cast<size_t>(rank), 1);
  shape[0] = present.size(0);
  shape[1] = present.size(1);
  return present.view(shape);
}

// Mean of values (B, C, ...) over the entries of present dancers. `where`, not a product, so
// that whatever a padding dancer holds (even inf) cannot reach the result or its gradient.
inline torch::Tensor present_mean(const torch::Tensor& values, const torch::Tensor& present) {
  if (everyone_present(present)) return values.mean();
  const auto mask = dancer_dims(present, values.dim()).expand_as(values);
  return torch::where(mask, values, torch::zeros_like(values)).sum() / mask.sum();
}

// Mean squared error over the present dancers of (B, C, ...) tensors; mse_loss itself when
// everyone is present.
inline torch::Tensor present_mse(const torch::Tensor& prediction, const torch::Tensor& target,
                                 const torch::Tensor& present) {
  if (everyone_present(present)) return torch::mse_loss(prediction, target);
  return present_mean((prediction - target).pow(2), present);
}

// (B, C) additive attention bias over key dancers: 0 for present dancers, -inf for padding, so
// softmax gives padding keys exactly zero weight. Undefined when everyone is present (no bias
// is added at all). A query always keeps some real key as long as each sample has one real
// dancer, so no softmax row is all -inf.
inline torch::Tensor absent_key_bias(const torch::Tensor& present, const torch::TensorOptions& options) {
  if (everyone_present(present)) return {};
  const auto zero = torch::zeros(present.sizes(), options);
  return zero.masked_fill(~present.to(zero.device()), -std::numeric_limits<float>::infinity());
}

// values (B, C, ...) with the entries of the padding dancers of `present` (B, C) set to zero.
inline torch::Tensor zero_absent(const torch::Tensor& values, const torch::Tensor& present) {
  if (everyone_present(present)) return values;
  return values.masked_fill(~dancer_dims(present, values.dim()), 0);
}

}  // namespace troupe::model
