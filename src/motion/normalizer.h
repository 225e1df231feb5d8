#pragma once
// Min-max scaling of every feature to [-1, 1] (sklearn MinMaxScaler(feature_range=(-1, 1),
// clip=True) semantics), fitted ONCE on a whole training set and stored with the models. The
// official code refits it per clip, which makes model outputs unscalable (tcdiff_reference.md §8).
#include <torch/torch.h>

#include <string>

namespace troupe::motion {

// Running per-feature minimum and maximum over batches of rows (..., F), so a training set can
// be scanned in pieces.
class MinMaxStats {
 public:
  void add(const torch::Tensor& rows);
  bool empty() const { return !min_.defined(); }
  const torch::Tensor& min() const { return min_; }
  const torch::Tensor& max() const { return max_; }

 private:
  torch::Tensor min_, max_;  // (F,) float64
};

class Normalizer {
 public:
  Normalizer() = default;
  explicit Normalizer(const MinMaxStats& stats);
  static Normalizer fit(const torch::Tensor& rows);

  bool fitted() const { return scale_.defined(); }
  int64_t features() const { return scale_.size(0); }
  // x * scale + offset, clipped to [-1, 1]. A constant feature maps to -1.
  torch::Tensor normalize(const torch::Tensor& x) const;
  torch::Tensor unnormalize(const torch::Tensor& x) const;
  // The plain affine inverse, without clipping: for losses, where clipping would zero the
  // gradient of out-of-range predictions.
  torch::Tensor unnormalize_unclipped(const torch::Tensor& x) const;
  // x * scale + offset without clipping: for conditions (a user's trajectory) that may leave the
  // training range and must still come back unchanged through unnormalize_unclipped.
  torch::Tensor normalize_unclipped(const torch::Tensor& x) const;
  // The normalizer of features [begin, end), e.g. the root x, y of the 151-d vector.
  Normalizer slice(int64_t begin, int64_t end) const;

  // The stored form: x * scale + offset per feature, (F,) float64 each. from_stored throws Error
  // unless both are finite, of one shape, and every scale is positive.
  const torch::Tensor& scale() const { return scale_; }
  const torch::Tensor& offset() const { return offset_; }
  static Normalizer from_stored(torch::Tensor scale, torch::Tensor offset);

  void save(const std::string& path) const;  // atomic
  static Normalizer load(const std::string& path);

 private:
  torch::Tensor scale_, offset_;  // (F,) float64
};

}  // namespace troupe::motion
