#pragma once
// FNV-1a, 64 bit: a fast non-cryptographic fingerprint for cache validity checks (is this the
// file we wrote? did the dataset or the options change?), not for security.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace troupe {

class Fnv1a64 {
 public:
  Fnv1a64& add(const void* data, size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < size; ++i) hash_ = (hash_ ^ bytes[i]) * kPrime;
    return *this;
  }
  Fnv1a64& add(const std::string& text) { return add(text.data(), text.size()).add("\0", 1); }
  Fnv1a64& add(int64_t value) { return add(&value, sizeof value); }
  uint64_t value() const { return hash_; }
  std::string hex() const {
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash_));
    return text;
  }

 private:
  static constexpr uint64_t kOffsetBasis = 14695981039346656037ull;
  static constexpr uint64_t kPrime = 1099511628211ull;
  uint64_t hash_ = kOffsetBasis;
};

}  // namespace troupe
