#pragma once
// Troupe-Synth's randomness. Uniform numbers come straight from the engine's 64-bit output: the
// standard distributions are implementation-defined, and a seed must give the same dataset with
// every standard library.
#include <cstddef>
#include <cstdint>
#include <random>

namespace troupe::synth {

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  uint64_t raw() { return engine_(); }
  double unit() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * unit(); }
  double noise() { return uniform(-1.0, 1.0); }
  size_t below(size_t n) { return static_cast<size_t>(unit() * static_cast<double>(n)); }

 private:
  std::mt19937_64 engine_;
};

// An independent seed for item `index` of a run seeded with `seed` (SplitMix64's finalizer), so
// every sequence can be made on its own, in any order, on any thread.
inline uint64_t mix_seed(uint64_t seed, uint64_t index) {
  uint64_t z = seed + 0x9e3779b97f4a7c15ull * (index + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

}  // namespace troupe::synth
