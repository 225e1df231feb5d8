// The fused CPU attention kernel against two independent computations of Eq. 3: a loop over
// every (query, key) pair written straight from the formula, and the libtorch-operation
// reference (the CUDA path), for outputs and for the gradients of q, k, v and B.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "model/dbn/causal_attention.h"

namespace troupe::dbn {
namespace {

struct Case {
  int64_t batch, heads, dancers, frames, dim, window;
};

struct Inputs {
  torch::Tensor q, k, v, lag_bias, present;
};

Inputs random_inputs(const Case& c, bool with_padding, uint64_t seed) {
  torch::manual_seed(seed);
  const auto tokens = c.dancers * c.frames;
  Inputs in;
  in.q = torch::randn({c.batch, c.heads, tokens, c.dim}).requires_grad_();
  in.k = torch::randn({c.batch, c.heads, tokens, c.dim}).requires_grad_();
  in.v = torch::randn({c.batch, c.heads, tokens, c.dim}).requires_grad_();
  in.lag_bias = (2.0 * torch::randn({c.heads, c.window})).requires_grad_();
  if (with_padding) {
    // Sample b keeps its first max(1, C - b) dancers.
    in.present = torch::ones({c.batch, c.dancers}, torch::kBool);
    for (int64_t b = 0; b < c.batch; ++b) {
      const auto real = std::max<int64_t>(1, c.dancers - b);
      if (real < c.dancers) in.present[b].narrow(0, real, c.dancers - real).fill_(false);
    }
  }
  return in;
}

// softmax over keys (c', t') with t' <= t and c' real of q.k + B[t - t'], straight from Eq. 3,
// in double precision.
torch::Tensor brute_force(const Inputs& in, int64_t frames) {
  const auto q = in.q.detach().to(torch::kDouble), k = in.k.detach().to(torch::kDouble),
             v = in.v.detach().to(torch::kDouble), bias = in.lag_bias.detach().to(torch::kDouble);
  const int64_t batch = q.size(0), heads = q.size(1), tokens = q.size(2), dim = q.size(3);
  const auto qa = q.accessor<double, 4>(), ka = k.accessor<double, 4>(), va = v.accessor<double, 4>();
  const auto ba = bias.accessor<double, 2>();
  const auto present = in.present.defined() ? in.present : torch::ones({batch, tokens / frames}, torch::kBool);
  const auto pa = present.accessor<bool, 2>();
  auto out = torch::zeros_like(q);
  auto oa = out.accessor<double, 4>();
  for (int64_t b = 0; b < batch; ++b) {
    for (int64_t h = 0; h < heads; ++h) {
      for (int64_t i = 0; i < tokens; ++i) {
        const int64_t t = i % frames;
        std::vector<double> weight(static_cast<size_t>(tokens), 0.0);
        double max = -std::numeric_limits<double>::infinity(), total = 0.0;
        for (int64_t pass = 0; pass < 2; ++pass) {
          for (int64_t j = 0; j < tokens; ++j) {
            const int64_t key_dancer = j / frames, key_frame = j % frames;
            if (key_frame > t || !pa[b][key_dancer]) continue;
            double score = ba[h][t - key_frame];
            for (int64_t c = 0; c < dim; ++c) score += qa[b][h][i][c] * ka[b][h][j][c];
            if (pass == 0) {
              max = std::max(max, score);
            } else {
              weight[static_cast<size_t>(j)] = std::exp(score - max);
              total += weight[static_cast<size_t>(j)];
            }
          }
        }
        for (int64_t j = 0; j < tokens; ++j) {
          for (int64_t c = 0; c < dim; ++c) oa[b][h][i][c] += weight[static_cast<size_t>(j)] / total * va[b][h][j][c];
        }
      }
    }
  }
  return out.to(torch::kFloat);
}

double max_difference(const torch::Tensor& a, const torch::Tensor& b) { return (a - b).abs().max().item<double>(); }

std::string name(const Case& c) {
  return "B" + std::to_string(c.batch) + " heads " + std::to_string(c.heads) + " C" + std::to_string(c.dancers) +
         " T" + std::to_string(c.frames) + " d" + std::to_string(c.dim);
}

// Head widths 8 (the paper's), 16 and 32 (the kernel's other compiled widths), 3 and 20 (its
// generic path), lengths around its 16-key blocks, and 1 to 7 dancers: the forward pass takes
// the queries of a frame in groups of up to 5 (7 = 5 + 2).
const Case kCases[] = {{1, 2, 1, 1, 8, 4},   {2, 3, 2, 7, 3, 9},    {2, 2, 3, 17, 20, 20},
                       {3, 8, 5, 33, 8, 40}, {1, 2, 2, 9, 16, 12}, {1, 1, 3, 6, 32, 6},
                       {2, 2, 7, 5, 8, 6},   {1, 2, 4, 11, 16, 11}};

TEST(CausalTrajectoryAttention, MatchesTheFormulaTermByTerm) {
  for (const auto& c : kCases) {
    for (bool padding : {false, true}) {
      const auto in = random_inputs(c, padding, 1);
      torch::NoGradGuard no_grad;
      const auto fused = causal_trajectory_attention(in.q, in.k, in.v, in.lag_bias, in.present, c.frames);
      EXPECT_LT(max_difference(fused, brute_force(in, c.frames)), 2e-5) << name(c) << (padding ? " padded" : "");
    }
  }
}

TEST(CausalTrajectoryAttention, GradientsMatchTheLibtorchReference) {
  for (const auto& c : kCases) {
    for (bool padding : {false, true}) {
      const auto in = random_inputs(c, padding, 2);
      const auto d_out = torch::randn({c.batch, c.heads, c.dancers * c.frames, c.dim});
      const std::vector<torch::Tensor> wrt = {in.q, in.k, in.v, in.lag_bias};
      const auto fused = causal_trajectory_attention(in.q, in.k, in.v, in.lag_bias, in.present, c.frames);
      const auto reference =
          causal_trajectory_attention_reference(in.q, in.k, in.v, in.lag_bias, in.present, c.frames);
      EXPECT_LT(max_difference(fused, reference), 2e-5) << name(c);
      const auto fused_grads = torch::autograd::grad({fused}, wrt, {d_out});
      const auto reference_grads = torch::autograd::grad({reference}, wrt, {d_out});
      const char* names[] = {"dq", "dk", "dv", "dB"};
      for (size_t g = 0; g < wrt.size(); ++g) {
        const double scale = 1.0 + reference_grads[g].abs().max().item<double>();
        EXPECT_LT(max_difference(fused_grads[g], reference_grads[g]) / scale, 2e-5)
            << name(c) << (padding ? " padded " : " ") << names[g];
      }
    }
  }
}

// The navigator passes q as a view of its (B, N, heads * d) projection and k, v as the two halves
// of one (B, N, 2 * heads * d) product; the kernel reads them in place, with the same results
// and gradients as for packed (B, heads, N, d) inputs.
TEST(CausalTrajectoryAttention, ReadsTheProjectionsLayoutsInPlace) {
  const Case c{2, 4, 3, 7, 8, 9};
  const auto in = random_inputs(c, true, 4);
  const int64_t tokens = c.dancers * c.frames, width = c.heads * c.dim;
  const auto rows_of = [&](const torch::Tensor& heads) {
    return heads.detach().transpose(1, 2).reshape({c.batch, tokens, width});
  };
  const auto heads_of = [&](const torch::Tensor& rows) {
    return rows.view({c.batch, tokens, c.heads, c.dim}).transpose(1, 2);
  };
  const auto q_rows = rows_of(in.q).requires_grad_();
  const auto kv_rows = torch::cat({rows_of(in.k), rows_of(in.v)}, -1).requires_grad_();
  const auto q = heads_of(q_rows), k = heads_of(kv_rows.narrow(-1, 0, width));
  const auto v = heads_of(kv_rows.narrow(-1, width, width));
  const auto packed = causal_trajectory_attention(in.q, in.k, in.v, in.lag_bias, in.present, c.frames);
  const auto in_place = causal_trajectory_attention(q, k, v, in.lag_bias, in.present, c.frames);
  EXPECT_TRUE(torch::equal(in_place, packed));
  const auto d_out = torch::randn_like(packed);
  const auto packed_grads = torch::autograd::grad({packed}, {in.q, in.k, in.v}, {d_out});
  const auto in_place_grads = torch::autograd::grad({in_place}, {q_rows, kv_rows}, {d_out});
  EXPECT_TRUE(torch::equal(in_place_grads[0], rows_of(packed_grads[0])));
  EXPECT_TRUE(torch::equal(in_place_grads[1], torch::cat({rows_of(packed_grads[1]), rows_of(packed_grads[2])}, -1)));
}

// Queries of the last Tq frames only (what generation reads) give the rows of those frames of
// the full computation, on both paths, with the same gradients.
TEST(CausalTrajectoryAttention, QueriesOfTheLastFramesGiveThoseFramesRows) {
  const Case c{2, 3, 4, 19, 8, 20};
  const auto in = random_inputs(c, true, 3);
  const auto last_frames = [&](const torch::Tensor& x, int64_t count) {
    return x.reshape({c.batch, c.heads, c.dancers, c.frames, c.dim})
        .narrow(3, c.frames - count, count)
        .reshape({c.batch, c.heads, c.dancers * count, c.dim});
  };
  const auto full = causal_trajectory_attention(in.q, in.k, in.v, in.lag_bias, in.present, c.frames);
  for (int64_t count : {1, 5, 19}) {
    const auto q = last_frames(in.q, count);
    const auto fused = causal_trajectory_attention(q, in.k, in.v, in.lag_bias, in.present, c.frames);
    const auto reference = causal_trajectory_attention_reference(q, in.k, in.v, in.lag_bias, in.present, c.frames);
    EXPECT_LT(max_difference(fused, last_frames(full, count)), 1e-6) << count;
    EXPECT_LT(max_difference(reference, last_frames(full, count)), 2e-5) << count;
    const std::vector<torch::Tensor> wrt = {in.q, in.k, in.v, in.lag_bias};
    const auto d_out = torch::randn_like(fused);
    const auto fused_grads = torch::autograd::grad({fused}, wrt, {d_out}, true);
    const auto reference_grads = torch::autograd::grad({reference}, wrt, {d_out}, true);
    for (size_t g = 0; g < wrt.size(); ++g) {
      const double scale = 1.0 + reference_grads[g].abs().max().item<double>();
      EXPECT_LT(max_difference(fused_grads[g], reference_grads[g]) / scale, 2e-5) << count << " gradient " << g;
    }
  }
}

// Lags beyond the call's length have no gradient, and padding dancers' keys and values none.
TEST(CausalTrajectoryAttention, UnusedLagsAndPaddingKeysGetNoGradient) {
  const Case c{2, 2, 3, 6, 8, 10};
  const auto in = random_inputs(c, true, 3);
  const auto out = causal_trajectory_attention(in.q, in.k, in.v, in.lag_bias, in.present, c.frames);
  const auto grads = torch::autograd::grad({out.sum()}, {in.k, in.v, in.lag_bias});
  EXPECT_EQ(grads[2].narrow(1, c.frames, c.window - c.frames).abs().max().item<float>(), 0.0f);
  // Sample 1 keeps dancers 0 and 1: dancer 2's tokens are 12..17.
  EXPECT_EQ(grads[0][1].narrow(1, 2 * c.frames, c.frames).abs().max().item<float>(), 0.0f);
  EXPECT_EQ(grads[1][1].narrow(1, 2 * c.frames, c.frames).abs().max().item<float>(), 0.0f);
  EXPECT_GT(grads[1][0].narrow(1, 2 * c.frames, c.frames).abs().max().item<float>(), 0.0f);
}

// Scores far apart (one weight ~1, the rest underflow) stay finite and pick the largest key.
TEST(CausalTrajectoryAttention, ExtremeScoresStayFinite) {
  const Case c{1, 1, 2, 4, 8, 4};
  auto in = random_inputs(c, false, 4);
  torch::NoGradGuard no_grad;
  in.q.mul_(100.0);
  const auto fused = causal_trajectory_attention(in.q, in.k, in.v, in.lag_bias, in.present, c.frames);
  EXPECT_TRUE(torch::isfinite(fused).all().item<bool>());
  EXPECT_LT(max_difference(fused, brute_force(in, c.frames)), 1e-3);
}

}  // namespace
}  // namespace troupe::dbn
