#pragma once
// The counter-based dropout mask (dropout.h) element by element, for kernels that apply it to
// blocks of a tensor they never materialise: element i of a tensor, in row-major order, is kept
// unless hash(seed, i) < p * 2^32. Include only from sources whose loops should vectorise
// (TROUPE_VECTOR_CLONES functions).
#include <cmath>
#include <cstdint>

#include "core/vector_clones.h"

namespace troupe::model {

// lowbias32 (C. Wellons' integer hash) of the element index mixed with the seed.
TROUPE_INLINE uint32_t element_hash(int64_t index, uint32_t seed) {
  uint32_t x = static_cast<uint32_t>(index) * 0x9E3779B9u ^ static_cast<uint32_t>(index >> 32) * 0x85EBCA6Bu ^ seed;
  x ^= x >> 16;
  x *= 0x7FEB352Du;
  x ^= x >> 15;
  x *= 0x846CA68Bu;
  x ^= x >> 16;
  return x;
}

struct MaskParameters {
  uint32_t seed, threshold;  // element i is kept when hash(seed, first + i) >= threshold
  float keep_scale;
  int64_t first;  // the mask's first element in the whole mask (batch_shard.h), 0 for all of it
  MaskParameters(double p, uint32_t seed, int64_t first = 0)
      : seed(seed),
        threshold(static_cast<uint32_t>(std::ldexp(p, 32))),  // < 2^32 since p < 1
        keep_scale(static_cast<float>(1.0 / (1.0 - p))),
        first(first) {}
  // 0 where element i is dropped, 1 / (1 - p) where it is kept.
  TROUPE_INLINE float at(int64_t i) const { return element_hash(first + i, seed) >= threshold ? keep_scale : 0.0f; }
};

}  // namespace troupe::model
