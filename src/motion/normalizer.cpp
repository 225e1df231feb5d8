#include "motion/normalizer.h"

#include <limits>

#include "core/atomic_file.h"
#include "core/error.h"

namespace troupe::motion {

void MinMaxStats::add(const torch::Tensor& rows) {
  const auto flat = rows.detach().to(torch::kFloat64).reshape({-1, rows.size(-1)});
  if (flat.size(0) == 0) return;
  TORCH_CHECK(empty() || flat.size(1) == min_.size(0), "MinMaxStats: feature count changed from ", min_.size(0),
              " to ", flat.size(1));
  const auto lo = std::get<0>(flat.min(0)), hi = std::get<0>(flat.max(0));
  min_ = empty() ? lo : torch::minimum(min_, lo);
  max_ = max_.defined() ? torch::maximum(max_, hi) : hi;
}

Normalizer::Normalizer(const MinMaxStats& stats) {
  TORCH_CHECK(!stats.empty(), "Normalizer: cannot fit on no data");
  auto range = stats.max() - stats.min();
  // sklearn treats ranges below 10 float32 epsilons as constant features and keeps them unscaled.
  const double tiny = 10.0 * std::numeric_limits<float>::epsilon();
  range = torch::where(range < tiny, torch::ones_like(range), range);
  scale_ = 2.0 / range;
  offset_ = -1.0 - stats.min() * scale_;
}

Normalizer Normalizer::fit(const torch::Tensor& rows) {
  MinMaxStats stats;
  stats.add(rows);
  return Normalizer(stats);
}

torch::Tensor Normalizer::normalize(const torch::Tensor& x) const { return normalize_unclipped(x).clamp(-1.0, 1.0); }

torch::Tensor Normalizer::normalize_unclipped(const torch::Tensor& x) const {
  TORCH_CHECK(fitted(), "Normalizer: not fitted");
  const auto scale = scale_.to(x.options()), offset = offset_.to(x.options());
  return x * scale + offset;
}

Normalizer Normalizer::slice(int64_t begin, int64_t end) const {
  TORCH_CHECK(fitted() && 0 <= begin && begin < end && end <= features(), "Normalizer: bad feature range");
  Normalizer part;
  part.scale_ = scale_.narrow(0, begin, end - begin).clone();
  part.offset_ = offset_.narrow(0, begin, end - begin).clone();
  return part;
}

torch::Tensor Normalizer::unnormalize(const torch::Tensor& x) const { return unnormalize_unclipped(x.clamp(-1.0, 1.0)); }

torch::Tensor Normalizer::unnormalize_unclipped(const torch::Tensor& x) const {
  TORCH_CHECK(fitted(), "Normalizer: not fitted");
  const auto scale = scale_.to(x.options()), offset = offset_.to(x.options());
  return (x - offset) / scale;
}

Normalizer Normalizer::from_stored(torch::Tensor scale, torch::Tensor offset) {
  if (scale.dim() != 1 || offset.sizes() != scale.sizes() || !torch::isfinite(scale).all().item<bool>() ||
      !torch::isfinite(offset).all().item<bool>() || (scale <= 0).any().item<bool>())
    throw Error("the normalizer is malformed (wrong shape or non-finite values)");
  Normalizer n;
  n.scale_ = scale.to(torch::kFloat64);
  n.offset_ = offset.to(torch::kFloat64);
  return n;
}

void Normalizer::save(const std::string& path) const {
  TORCH_CHECK(fitted(), "Normalizer: not fitted");
  torch::serialize::OutputArchive archive;
  archive.write("normalizer.scale", scale_);
  archive.write("normalizer.offset", offset_);
  write_path_atomically(path, [&](const std::string& tmp) { archive.save_to(tmp); });
}

Normalizer Normalizer::load(const std::string& path) {
  torch::serialize::InputArchive archive;
  torch::Tensor scale, offset;
  try {
    archive.load_from(path);
    archive.read("normalizer.scale", scale);
    archive.read("normalizer.offset", offset);
  } catch (const c10::Error& e) {
    fail_file(path, "not a readable normalizer file (missing, truncated or corrupt)");
  }
  try {
    return from_stored(scale, offset);
  } catch (const Error& e) {
    fail_file(path, e.what());
  }
}

}  // namespace troupe::motion
