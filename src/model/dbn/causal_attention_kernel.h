#pragma once
// The fused CPU kernel behind causal_trajectory_attention (causal_attention.h), on plain float
// arrays. One call handles one (sample, head): the forward pass takes the queries of one frame
// together (they see the same keys), the backward pass one query at a time; their scores against
// the keys they may see live in a small buffer, never as an (N, N) matrix, and the backward pass
// recomputes them. Torch-free, so that it compiles with the flags that let its loops vectorise.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace troupe::dbn::kernel {

// One (sample, head)'s keys, values and bias B, laid out so that the keys a query at frame t
// may see are a prefix: key dancers are only the real ones (r = 0..R-1), keys go frame-major
// (key j = m * R + r is real dancer r at frame m), and channels are rows (kt[c * stride + j]), so
// every inner loop runs over consecutive keys. Channel rows are zero-padded to whole blocks of
// kKeyBlock keys, so that loops over visible keys can run over whole blocks.
constexpr int64_t kKeyBlock = 16;

class HeadKeys {
 public:
  // k, v: one row of d channels per token c*T + t, rows row_stride floats apart (d when the
  // head's rows are packed, heads * d when they interleave with the other heads');
  // reversed_bias (T): [T - 1 - l] = B[h, l]; key_dancers: the real dancers, ascending.
  HeadKeys(const float* k, const float* v, const float* reversed_bias, const std::vector<int64_t>& key_dancers,
           int64_t frames, int64_t dim, int64_t row_stride);

  int64_t size() const { return size_; }
  int64_t stride() const { return stride_; }  // of the channel rows: size() rounded up to whole blocks
  static int64_t padded(int64_t keys) { return (keys + kKeyBlock - 1) / kKeyBlock * kKeyBlock; }
  // A query at frame t sees key frames 0..t of every real dancer: the first `visible(t)` keys.
  int64_t visible(int64_t t) const { return (t + 1) * dancers_; }
  const float* key_channel(int64_t c) const { return kt_.data() + c * stride_; }
  const float* value_channel(int64_t c) const { return vt_.data() + c * stride_; }
  // B at lag t - m for each visible key (of frame m), readable up to padded(visible(t)).
  const float* bias_for(int64_t t) const { return bias_.data() + (frames_ - 1 - t) * dancers_; }
  // The token (row) of key j, and the frame it is at.
  int64_t token_of(int64_t j) const { return key_dancers_[static_cast<size_t>(j % dancers_)] * frames_ + j / dancers_; }
  int64_t frame_of(int64_t j) const { return j / dancers_; }

 private:
  int64_t frames_, dancers_, size_, stride_;
  std::vector<int64_t> key_dancers_;
  std::vector<float> kt_, vt_, bias_;
};

// One (sample, head)'s queries: one row of d channels per token c*frames + t, already scaled by
// 1/sqrt(d), rows row_stride floats apart like HeadKeys'; the output rows (out, d_out, dq) are
// laid out the same way. They may be the last `frames` frames of every dancer only (generation
// needs just the newest predictions): query frame t is key frame first_frame + t.
struct HeadQueries {
  int64_t frames = 0, dim = 0, tokens = 0;
  const float* q = nullptr;
  int64_t first_frame = 0;
  int64_t row_stride = 0;
  int64_t key_frame(int64_t row) const { return first_frame + row % frames; }
};

// out rows = softmax over the visible keys of q k^T + B, times v; log_sum_exp (tokens, packed)
// keeps each row's normaliser for the backward pass.
void attention_forward(const HeadQueries& queries, const HeadKeys& keys, float* out, float* log_sum_exp);

// Gradients of one (sample, head): dq in the queries' row layout, the key side in HeadKeys' layout
// (accumulated, so they start at zero).
struct HeadGradients {
  HeadGradients(const HeadKeys& keys, int64_t dim);
  float* dq = nullptr;
  std::vector<float> dkt, dvt, d_bias;
};

// From the forward's out and log_sum_exp and the output gradient d_out (the queries' row layout).
void attention_backward(const HeadQueries& queries, const HeadKeys& keys, const float* out, const float* log_sum_exp,
                        const float* d_out, HeadGradients& grad);

}  // namespace troupe::dbn::kernel
