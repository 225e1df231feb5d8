#include "model/dbn/lstm_kernel.h"

#include <vector>

#include "model/common/vector_math.h"

namespace troupe::dbn::kernel {
using namespace model::vector_math;

TROUPE_VECTOR_CLONES
void lstm_layer(const float* gates_in, const float* w_hh_t, int64_t sequences, int64_t frames, int64_t hidden,
                float* out) {
  const int64_t width = 4 * hidden;
  const std::vector<float> h_zero(static_cast<size_t>(hidden), 0.0f);
  std::vector<float> gates(static_cast<size_t>(width)), cell(static_cast<size_t>(hidden));
  for (int64_t s = 0; s < sequences; ++s) {
    std::fill(cell.begin(), cell.end(), 0.0f);
    const float* h_prev = h_zero.data();
    for (int64_t t = 0; t < frames; ++t) {
      const float* in = gates_in + (s * frames + t) * width;
      std::copy(in, in + width, gates.begin());
      for (int64_t k = 0; k < hidden; ++k) axpy(h_prev[k], w_hh_t + k * width, gates.data(), width);
      float* h = out + (s * frames + t) * hidden;
      const float *i = gates.data(), *f = i + hidden, *g = f + hidden, *o = g + hidden;
      float* c = cell.data();
      for (int64_t j = 0; j < hidden; ++j) {
        c[j] = sigmoid(f[j]) * c[j] + sigmoid(i[j]) * tanh(g[j]);
        h[j] = sigmoid(o[j]) * tanh(c[j]);
      }
      h_prev = h;
    }
  }
}

}  // namespace troupe::dbn::kernel
