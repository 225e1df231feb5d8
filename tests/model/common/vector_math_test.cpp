// The vector math of the CPU kernels (model/common/vector_math.h) against libm.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "model/common/vector_math.h"

namespace troupe::model::vector_math {
namespace {

TEST(VectorMath, ExpSigmoidAndTanhMatchLibm) {
  double worst_exp = 0.0, worst_sigmoid = 0.0, worst_tanh = 0.0;
  for (double x = -100.0; x <= 100.0; x += 0.0137) {
    const auto xf = static_cast<float>(x);
    if (xf <= 0.0f) {
      const double exact = std::exp(static_cast<double>(xf));
      if (exact > 1e-30) worst_exp = std::max(worst_exp, std::abs(exp_nonpositive(xf) - exact) / exact);
    }
    worst_sigmoid =
        std::max(worst_sigmoid, std::abs(sigmoid(xf) - 1.0 / (1.0 + std::exp(-static_cast<double>(xf)))));
    worst_tanh = std::max(worst_tanh, std::abs(tanh(xf) - std::tanh(static_cast<double>(xf))));
  }
  EXPECT_LT(worst_exp, 5e-7);
  EXPECT_LT(worst_sigmoid, 2e-7);
  EXPECT_LT(worst_tanh, 3e-7);
  EXPECT_EQ(exp_nonpositive(0.0f), 1.0f);
  EXPECT_EQ(exp_nonpositive(-87.5f), 0.0f);  // below the normal range: exactly 0
  EXPECT_EQ(exp_nonpositive(-std::numeric_limits<float>::infinity()), 0.0f);  // masked scores
  EXPECT_GT(exp_nonpositive(-86.9f), 0.0f);
  EXPECT_EQ(tanh(0.0f), 0.0f);
}

}  // namespace
}  // namespace troupe::model::vector_math
