// Building blocks with fast paths: the attention (scale folded into q; rotary positions in one
// pass; blocks of queries, in sampling and in training) computes the textbook
// softmax(q k^T / sqrt(d_head) + key bias) v on each of its paths; LayerNorm and Mish run bf16
// inputs in fp32 and give fp32 inputs the library's result.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "model/common/dropout.h"
#include "model/tcdiff/cpu_kernels.h"
#include "model/tcdiff/layers.h"

namespace troupe::tcdiff {
namespace {

// softmax(q k^T / sqrt(d_head)) v from the module's own weights, written out step by step.
torch::Tensor reference_attention(MultiHeadAttention& attention, int64_t heads, const torch::Tensor& queries,
                                  const torch::Tensor& keys_values, const Rotary& rotary_q, const Rotary& rotary_k,
                                  const torch::Tensor& key_bias) {
  const auto p = attention->named_parameters();
  const auto project = [&](const std::string& name, const torch::Tensor& x) {
    return torch::nn::functional::linear(x, p[name + ".weight"], p[name + ".bias"]);
  };
  const auto split = [&](const torch::Tensor& x) { return x.view({x.size(0), x.size(1), heads, -1}).transpose(1, 2); };
  const auto q = rotary_q.apply(split(project("to_q", queries)));
  const auto k = rotary_k.apply(split(project("to_k", keys_values)));
  const auto v = split(project("to_v", keys_values));
  const auto scores = torch::matmul(q, k.transpose(-1, -2)) / std::sqrt(double(q.size(-1)));
  const auto weights = torch::softmax(scores + key_bias.view({key_bias.size(0), 1, 1, -1}), -1);
  return project("to_out", torch::matmul(weights, v).transpose(1, 2).reshape({queries.size(0), queries.size(1), -1}));
}

void expect_textbook_attention(int64_t dim, int64_t heads, int64_t query_count, int64_t key_count) {
  torch::manual_seed(4);
  MultiHeadAttention attention(dim, heads, 0.0);
  const auto queries = torch::randn({2, query_count, dim}), memory = torch::randn({2, key_count, dim});
  const auto rotary_q = Rotary::at_positions(torch::arange(query_count), dim / heads);
  const auto rotary_k = Rotary::at_positions(torch::arange(key_count), dim / heads);
  auto key_bias = torch::zeros({2, key_count});
  key_bias[1].narrow(0, key_count / 2, key_count - key_count / 2) = -std::numeric_limits<float>::infinity();
  const auto expected = reference_attention(attention, heads, queries, memory, rotary_q, rotary_k, key_bias);
  const auto with_grad = attention(queries, memory, rotary_q, rotary_k, key_bias);
  ASSERT_TRUE(with_grad.requires_grad());
  with_grad.sum().backward();  // the autograd path still differentiates
  torch::NoGradGuard no_grad;  // rotary positions in one pass, the softmax in place
  const auto without_grad = attention(queries, memory, rotary_q, rotary_k, key_bias);
  attention->eval();  // sampling: blocks of queries, no score tensor
  const auto sampling = attention(queries, memory, rotary_q, rotary_k, key_bias);
  EXPECT_TRUE(torch::allclose(with_grad, expected, 1e-5, 1e-6)) << (with_grad - expected).abs().max();
  EXPECT_TRUE(torch::allclose(without_grad, expected, 1e-5, 1e-6)) << (without_grad - expected).abs().max();
  EXPECT_TRUE(torch::allclose(sampling, expected, 1e-5, 1e-6)) << (sampling - expected).abs().max();
}

TEST(MultiHeadAttention, EqualsTheTextbookFormulaOnEveryPath) {
  expect_textbook_attention(32, 2, 9, 5);  // head dim 16: scale 1/4, a power of two
  expect_textbook_attention(24, 2, 9, 5);  // head dim 12: scale 1/sqrt(12), rounding differs
  // More queries than one sampling block (256), and half of sample 1's keys masked out.
  expect_textbook_attention(32, 4, 300, 270);
}

// Training differentiates through the blocked attention, whose backward pass recomputes the
// weights: the gradients of the inputs and of every weight equal those of the formula.
TEST(MultiHeadAttention, GradientsEqualTheTextbookFormulas) {
  torch::manual_seed(8);
  const int64_t dim = 32, heads = 4, query_count = 300, key_count = 270;
  MultiHeadAttention attention(dim, heads, 0.0);
  const auto queries = torch::randn({2, query_count, dim}).requires_grad_();
  const auto memory = torch::randn({2, key_count, dim}).requires_grad_();
  const auto rotary_q = Rotary::at_positions(torch::arange(query_count), dim / heads);
  const auto rotary_k = Rotary::at_positions(torch::arange(key_count), dim / heads);
  auto key_bias = torch::zeros({2, key_count});
  key_bias[0].narrow(0, 0, 100) = -std::numeric_limits<float>::infinity();
  const auto output_weights = torch::randn({2, query_count, dim});
  std::vector<torch::Tensor> inputs{queries, memory};
  for (const auto& parameter : attention->parameters()) inputs.push_back(parameter);
  const auto gradients = [&](const torch::Tensor& y) { return torch::autograd::grad({(y * output_weights).sum()}, inputs); };
  const auto fast = gradients(attention(queries, memory, rotary_q, rotary_k, key_bias));
  const auto expected =
      gradients(reference_attention(attention, heads, queries, memory, rotary_q, rotary_k, key_bias));
  for (size_t i = 0; i < inputs.size(); ++i) {
    EXPECT_TRUE(torch::allclose(fast[i], expected[i], 1e-4, 1e-5)) << i << ": " << (fast[i] - expected[i]).abs().max();
  }
}

// A data-parallel shard of the batch (its first element given) drops what the whole batch's
// attention drops in those samples.
TEST(BlockedAttention, DropoutOfAShardIsTheWholeBatchsInItsSamples) {
  torch::manual_seed(4);
  const auto q = torch::randn({2, 3, 40, 8}), k = torch::randn({2, 3, 30, 8}), v = torch::randn({2, 3, 30, 8});
  const auto whole = blocked_attention(q, k, v, {}, 0.3, 77);
  const auto second = blocked_attention(q.narrow(0, 1, 1), k.narrow(0, 1, 1), v.narrow(0, 1, 1), {}, 0.3, 77,
                                        3 * 40 * 30);
  EXPECT_TRUE(torch::allclose(second, whole.narrow(0, 1, 1), 1e-6, 1e-6));
  EXPECT_FALSE(torch::allclose(blocked_attention(q.narrow(0, 1, 1), k.narrow(0, 1, 1), v.narrow(0, 1, 1), {}, 0.3, 77),
                               whole.narrow(0, 1, 1), 1e-3, 1e-3));  // numbered from 0, the mask differs
}

// Dropout inside the blocked attention is apply_dropout's mask of the full weights, in the
// forward pass and, regenerated, in the backward pass. 1100 queries: more than one block in
// both passes (256 forward, 1024 backward), so dK and dV sum over blocks.
void expect_dropout_of_the_full_weights(int64_t query_count, int64_t key_count) {
  torch::manual_seed(9);
  const double p = 0.3;
  const uint32_t seed = 1234;
  const auto q = torch::randn({2, 3, query_count, 8}).requires_grad_();
  const auto k = torch::randn({2, 3, key_count, 8}).requires_grad_(), v = torch::randn({2, 3, key_count, 8}).requires_grad_();
  auto key_bias = torch::zeros({2, key_count});
  key_bias[1].narrow(0, key_count / 2, key_count - key_count / 2) = -std::numeric_limits<float>::infinity();
  const auto output_weights = torch::randn({2, query_count, 24});
  const auto gradients = [&](const torch::Tensor& y) {
    return torch::autograd::grad({(y * output_weights).sum()}, {q, k, v});
  };
  const auto y = blocked_attention(q, k, v, key_bias, p, seed);
  const auto weights =
      torch::softmax(torch::matmul(q, k.transpose(-1, -2)) + key_bias.view({2, 1, 1, key_count}), -1);
  const auto expected =
      torch::matmul(model::apply_dropout(weights, p, seed), v).transpose(1, 2).reshape({2, query_count, 24});
  EXPECT_TRUE(torch::allclose(y, expected, 1e-5, 1e-6)) << (y - expected).abs().max();
  EXPECT_FALSE(torch::allclose(y, blocked_attention(q, k, v, key_bias), 1e-2, 1e-2));  // dropout does act
  const auto fast = gradients(y), reference = gradients(expected);
  for (size_t i = 0; i < fast.size(); ++i) {
    EXPECT_TRUE(torch::allclose(fast[i], reference[i], 1e-4, 1e-5))
        << query_count << " queries, gradient " << i << ": " << (fast[i] - reference[i]).abs().max();
  }
}

TEST(BlockedAttention, DropoutIsTheMaskOfTheFullWeights) {
  expect_dropout_of_the_full_weights(300, 280);
  expect_dropout_of_the_full_weights(1100, 60);
}

// bf16 sampling: the blocked kernel on bf16 q, k, v (a strided v, as the attention passes it, and
// more queries than one block) lands as close to the float attention of the same bf16 inputs as
// libtorch's bf16 operations do, and keys masked out weigh nothing even under huge values.
TEST(BlockedAttention, Bf16InferenceIsAsCloseToFloatAsLibtorchsBf16) {
  torch::manual_seed(10);
  const int64_t queries = 1100, keys = 130;
  const auto q = torch::randn({2, 3, queries, 16}).to(torch::kBFloat16);
  const auto k = torch::randn({2, 3, keys, 16}).to(torch::kBFloat16);
  auto v_rows = torch::randn({2, keys, 3, 16});
  auto key_bias = torch::zeros({2, keys});
  key_bias[1].narrow(0, 100, keys - 100) = -std::numeric_limits<float>::infinity();
  v_rows[1].narrow(0, 100, keys - 100) = 1e4;
  const auto v = v_rows.to(torch::kBFloat16).transpose(1, 2);  // (B, heads, Lk, d) over (B, Lk, heads, d)
  const auto bias_view = key_bias.view({2, 1, 1, keys});
  const auto in_float = [](const torch::Tensor& t) { return t.to(torch::kFloat32); };
  const auto flat = [&](const torch::Tensor& out) { return in_float(out.transpose(1, 2).reshape({2, queries, 48})); };
  const auto expected = flat(torch::matmul(
      torch::softmax(torch::matmul(in_float(q), in_float(k).transpose(-1, -2)) + bias_view, -1), in_float(v)));
  torch::NoGradGuard no_grad;
  const auto libtorch_bf16 = flat(torch::matmul(
      torch::softmax(torch::matmul(q, k.transpose(-1, -2)) + bias_view.to(torch::kBFloat16), -1), v));
  const auto fast = blocked_attention(q, k, v, key_bias);
  ASSERT_EQ(fast.scalar_type(), torch::kBFloat16);
  const float fast_error = (in_float(fast) - expected).abs().max().item<float>();
  const float libtorch_error = (libtorch_bf16 - expected).abs().max().item<float>();
  EXPECT_LE(fast_error, libtorch_error) << "libtorch bf16 " << libtorch_error;
  // The scores (up to ~16 here) are rounded to bf16 (+-0.03) before the softmax, so weights move by
  // up to ~3 %; a leaked masked key would add ~1e4.
  EXPECT_LT(fast_error, 0.1f);
}

TEST(BlockedAttention, Bf16IsForInferenceOnly) {
  const auto x = torch::randn({1, 1, 4, 8}).to(torch::kBFloat16);
  EXPECT_THROW(blocked_attention(x, x, x, {}), c10::Error);  // gradients enabled
  torch::NoGradGuard no_grad;
  EXPECT_THROW(blocked_attention(x, x, x, {}, 0.1), c10::Error);  // dropout
}

// Float32 rotates in one pass (model/tcdiff/cpu_kernels.h); float64 takes the libtorch
// operations. Both must give the same rotation and the same gradient, for the transposed view
// the attention passes in.
TEST(Rotary, OnePassRotationAndItsGradientEqualTheOperations) {
  torch::manual_seed(6);
  const auto rotary = Rotary::at_positions(torch::arange(7), 8);
  const auto base = torch::randn({2, 7, 3, 8}, torch::kFloat64);
  const auto x64 = base.clone().requires_grad_(), x32 = base.to(torch::kFloat32).requires_grad_();
  const auto y64 = rotary.apply(x64.transpose(1, 2)), y32 = rotary.apply(x32.transpose(1, 2));
  EXPECT_LT((y32.to(torch::kFloat64) - y64).abs().max().item<double>(), 1e-6);
  const auto w = torch::randn({2, 3, 7, 8}, torch::kFloat64);
  const auto g64 = torch::autograd::grad({(y64 * w).sum()}, {x64})[0];
  const auto g32 = torch::autograd::grad({(y32 * w.to(torch::kFloat32)).sum()}, {x32})[0];
  EXPECT_LT((g32.to(torch::kFloat64) - g64).abs().max().item<double>(), 1e-5);
}

// Scaled tables rotate and scale in one go, with their gradient: by a power of two exactly the
// rotation times the factor (what the attention's queries rely on), otherwise up to rounding.
TEST(Rotary, ScaledTablesRotateAndScale) {
  torch::manual_seed(7);
  const auto rotary = Rotary::at_positions(torch::arange(7), 8);
  const auto x = torch::randn({2, 7, 3, 8}).transpose(1, 2).requires_grad_();
  EXPECT_TRUE(torch::equal(rotary.scaled(0.125).apply(x), rotary.apply(x) * 0.125));
  EXPECT_TRUE(torch::allclose(rotary.scaled(0.3).apply(x), rotary.apply(x) * 0.3, 1e-6, 1e-7));
  const auto w = torch::randn({2, 3, 7, 8});
  const auto g = torch::autograd::grad({(rotary.scaled(0.125).apply(x) * w).sum()}, {x})[0];
  EXPECT_TRUE(torch::equal(g, torch::autograd::grad({(rotary.apply(x) * w).sum()}, {x})[0] * 0.125));
}

// bf16 inference rotates in float and rounds once: within rounding of the float rotation of the
// same bf16 input, strided input too.
TEST(Rotary, Bf16RotationIsTheFloatRotationRoundedOnce) {
  torch::manual_seed(7);
  const auto rotary = Rotary::at_positions(torch::arange(7), 8);
  const auto x = torch::randn({2, 7, 3, 8}).to(torch::kBFloat16).transpose(1, 2);  // (B, heads, L, d), strided
  const auto reference = rotary.apply(x.to(torch::kFloat32));
  torch::NoGradGuard no_grad;
  const auto fast = rotary.apply(x);
  ASSERT_EQ(fast.scalar_type(), torch::kBFloat16);
  const auto error = (fast.to(torch::kFloat32) - reference).abs();
  EXPECT_TRUE((error <= reference.abs() * std::ldexp(1.0, -8) + 1e-30).all().item<bool>())
      << "max error " << error.max().item<float>();
}

// x W^T + b by a double-precision sum, for (B, L, in) inputs; and, with gradients, exactly
// nn::Linear's result and gradients (the same operations).
TEST(LinearOneDnn, EqualsTheLinearMapWithAndWithoutGradients) {
  torch::manual_seed(4);
  LinearOneDnn layer(48, 40);
  const auto x = torch::randn({2, 37, 48});
  const auto expected = (torch::matmul(x.to(torch::kFloat64), layer->weight.to(torch::kFloat64).t()) +
                         layer->bias.to(torch::kFloat64)).to(torch::kFloat32);
  {
    torch::NoGradGuard no_grad;
    const auto fast = layer(x);
    ASSERT_EQ(fast.sizes(), (std::vector<int64_t>{2, 37, 40}));
    EXPECT_TRUE(torch::allclose(fast, expected, 1e-5, 1e-5));
    EXPECT_TRUE(torch::allclose(layer(x.transpose(0, 1)), expected.transpose(0, 1), 1e-5, 1e-5)) << "strided input";
  }
  const auto x_grad = x.clone().requires_grad_(true);
  const auto y = layer(x_grad);
  torch::nn::Linear plain(48, 40);
  {
    torch::NoGradGuard no_grad;
    plain->weight.copy_(layer->weight);
    plain->bias.copy_(layer->bias);
  }
  EXPECT_TRUE(torch::equal(y, plain(x)));
  y.sum().backward();
  EXPECT_TRUE(torch::allclose(x_grad.grad(), layer->weight.sum(0).expand({2, 37, 48}), 1e-5, 1e-5));
  {
    torch::NoGradGuard no_grad;  // bf16 inference: the bias inside the product
    layer->to(torch::kBFloat16);
    const auto bf16 = layer(x.to(torch::kBFloat16));
    ASSERT_EQ(bf16.scalar_type(), torch::kBFloat16);
    const auto bf16_expected = (torch::matmul(x.to(torch::kBFloat16).to(torch::kFloat64),
                                              layer->weight.to(torch::kFloat64).t()) +
                                layer->bias.to(torch::kFloat64));
    const auto error = (bf16.to(torch::kFloat64) - bf16_expected).abs();
    EXPECT_TRUE((error <= bf16_expected.abs() * std::ldexp(1.0, -8) + 1e-6).all().item<bool>()) << error.max();
  }
}

// fp32 is the library's LayerNorm. bf16 is normalised in fp32 and rounded once: exactly so on the
// autograd path, and within one rounding on the inference kernel (its sums run in another order),
// for rows of 520 (whole vectors and a tail) and enough of them to split across threads.
TEST(LayerNormFp32, EqualsLayerNormInFp32AndNormalizesBf16InFp32) {
  torch::manual_seed(5);
  const int64_t width = 520;
  LayerNormFp32 norm(torch::nn::LayerNormOptions({width}));
  torch::nn::LayerNorm library(torch::nn::LayerNormOptions({width}));
  torch::NoGradGuard no_grad;
  for (auto* tensor : {&norm->weight, &norm->bias}) tensor->uniform_(-1, 1);
  library->weight.copy_(norm->weight);
  library->bias.copy_(norm->bias);
  const auto x = torch::randn({2, 300, width}) * 4 + 2;
  EXPECT_TRUE(torch::equal(norm(x), library(x)));
  norm->to(torch::kBFloat16);
  const auto x16 = x.to(torch::kBFloat16);
  const auto in_fp32 = torch::layer_norm(x16.to(torch::kFloat32), {width}, norm->weight.to(torch::kFloat32),
                                         norm->bias.to(torch::kFloat32));
  const auto y16 = norm(x16);
  ASSERT_EQ(y16.scalar_type(), torch::kBFloat16);
  const auto error = (y16.to(torch::kFloat32) - in_fp32).abs();
  EXPECT_TRUE((error <= in_fp32.abs() * std::ldexp(1.0, -8) + 1e-5).all().item<bool>()) << error.max();
  torch::GradMode::set_enabled(true);
  EXPECT_TRUE(torch::equal(norm(x16), in_fp32.to(torch::kBFloat16)));
  torch::GradMode::set_enabled(false);
}

// A block's residual sum x + (1 + scale) y + shift: the operations with gradients; in inference
// one pass that equals them in fp32 and rounds the float result once in bf16 (sample 1 has its
// own scale and shift, rows of 40 leave a tail).
TEST(Film, ResidualAddEqualsTheOperationsOnEveryPath) {
  torch::manual_seed(6);
  Film film(40);
  const auto x = torch::randn({2, 33, 40}), y = torch::randn({2, 33, 40}), time = torch::randn({2, 40});
  const auto with_grad = film->residual_add(x, y, time);
  ASSERT_TRUE(with_grad.requires_grad());
  torch::NoGradGuard no_grad;
  const auto expected = x + film(y, time);
  EXPECT_TRUE(torch::equal(with_grad, expected));
  EXPECT_TRUE(torch::allclose(film->residual_add(x, y, time), expected, 1e-6, 1e-6));
  EXPECT_TRUE(torch::allclose(film->residual_add(x.transpose(0, 1).contiguous().transpose(0, 1), y, time), expected,
                              1e-6, 1e-6)) << "strided x";
  film->to(torch::kBFloat16);
  const auto x16 = x.to(torch::kBFloat16), y16 = y.to(torch::kBFloat16), time16 = time.to(torch::kBFloat16);
  const auto fast = film->residual_add(x16, y16, time16);
  ASSERT_EQ(fast.scalar_type(), torch::kBFloat16);
  // The same bf16 scale and shift, the sum in float.
  const auto p = film->named_parameters();
  const auto scale_shift = torch::nn::functional::linear(mish_in_fp32(time16), p["to_scale_shift.weight"],
                                                         p["to_scale_shift.bias"]).to(torch::kFloat32).unsqueeze(1).chunk(2, -1);
  const auto reference = x.to(torch::kBFloat16).to(torch::kFloat32) + (1 + scale_shift[0]) * y16.to(torch::kFloat32) +
                         scale_shift[1];
  const auto error = (fast.to(torch::kFloat32) - reference).abs();
  EXPECT_TRUE((error <= reference.abs() * std::ldexp(1.0, -8) + 1e-6).all().item<bool>()) << error.max();
  const auto operations = (x16 + film(y16, time16)).to(torch::kFloat32);  // rounded after every operation
  EXPECT_LE(error.max().item<float>(), (operations - reference).abs().max().item<float>());
}

TEST(MishInFp32, KeepsTheInputTypeAndEqualsMishInFp32) {
  const auto x = torch::linspace(-4, 4, 33);
  EXPECT_TRUE(torch::equal(mish_in_fp32(x), torch::mish(x)));
  const auto x16 = x.to(torch::kBFloat16);
  EXPECT_TRUE(torch::equal(mish_in_fp32(x16), torch::mish(x16.to(torch::kFloat32)).to(torch::kBFloat16)));
}

}  // namespace
}  // namespace troupe::tcdiff
