#include "model/common/dropout.h"

#include <ATen/Parallel.h>

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "core/vector_clones.h"

namespace troupe::model {

namespace {

// lowbias32 (C. Wellons' integer hash) of the element index mixed with the seed.
inline uint32_t element_hash(int64_t index, uint32_t seed) {
  uint32_t x = static_cast<uint32_t>(index) * 0x9E3779B9u ^ static_cast<uint32_t>(index >> 32) * 0x85EBCA6Bu ^ seed;
  x ^= x >> 16;
  x *= 0x7FEB352Du;
  x ^= x >> 15;
  x *= 0x846CA68Bu;
  x ^= x >> 16;
  return x;
}

TROUPE_VECTOR_CLONES
void fill_mask(uint32_t seed, uint32_t threshold, float keep_scale, int64_t begin, int64_t end, float* mask) {
  for (int64_t i = begin; i < end; ++i) mask[i] = element_hash(i, seed) >= threshold ? keep_scale : 0.0f;
}

}  // namespace

DropoutImpl::DropoutImpl(double p) : p_(p) {
  if (!(p >= 0.0 && p < 1.0)) {
    std::ostringstream problem;
    problem << "dropout probability must be in [0, 1), got " << p;
    throw Error(problem.str());
  }
}

torch::Tensor DropoutImpl::forward(const torch::Tensor& x) {
  if (!is_training() || p_ == 0.0) return x;
  if (!x.device().is_cpu()) return torch::dropout(x, p_, true);  // GPUs draw masks fast already
  const auto seed = static_cast<uint32_t>(torch::randint(int64_t{1} << 32, {1}, torch::kLong).item<int64_t>());
  return x * dropout_mask(x, p_, seed).to(x.device(), x.scalar_type());
}

torch::Tensor dropout_mask(const torch::Tensor& x, double p, uint32_t seed) {
  auto mask = torch::empty(x.sizes(), torch::kFloat);
  const auto threshold = static_cast<uint32_t>(std::ldexp(p, 32));  // < 2^32 since p < 1
  const auto keep_scale = static_cast<float>(1.0 / (1.0 - p));
  float* data = mask.data_ptr<float>();
  at::parallel_for(0, mask.numel(), 1 << 16, [&](int64_t begin, int64_t end) {
    fill_mask(seed, threshold, keep_scale, begin, end, data);
  });
  return mask;
}

}  // namespace troupe::model
