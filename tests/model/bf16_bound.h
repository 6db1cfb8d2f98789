// The check every BF16-product test makes (amx_bf16_test.cc, avx512_bf16_test.cc): a product
// computed with BF16 operands and FP32 sums against the exact one in double.
//
// The bound: each operand is rounded to BF16 (relative error ≤ 2⁻⁹ each, round to nearest), so a
// product term is off by at most ≈ 2⁻⁸ of |a|·|b| and the sum by 2⁻⁸·Σ|a||b| plus FP32 summation
// rounding; the check allows 2⁻⁷·Σ|a||b| (twice that). On small integers (which BF16 holds exactly
// and whose FP32 sums are exact) it requires equality, so a wrong pairing of k, a transposed
// operand or a missed padding tile fails by order 1.
#pragma once

#include <torch/torch.h>

#include <cmath>
#include <string>

#include <gtest/gtest.h>

namespace rsd::nn {

// Small integers in [−8, 8] (exact in BF16) or standard normals.
inline at::Tensor DrawOperand(int64_t rows, int64_t cols, bool integers) {
  return integers ? torch::randint(-8, 9, {rows, cols}).to(at::kFloat) : torch::randn({rows, cols});
}

// out [m, n] against op(A)·op(B) (+ bias when defined): every element written, within the bound
// (or exact for integers). `name` says which case failed.
inline void ExpectBf16Product(const at::Tensor& out, const at::Tensor& a_op, const at::Tensor& b_op,
                              const at::Tensor& bias, bool integers, const std::string& name) {
  const at::Tensor a64 = a_op.to(at::kDouble), b64 = b_op.to(at::kDouble);
  at::Tensor exact = a64.matmul(b64);
  if (bias.defined()) exact = exact + bias.to(at::kDouble);
  ASSERT_FALSE(torch::isnan(out).any().item<bool>()) << name << ": an output was not written";
  if (integers) {
    EXPECT_TRUE(torch::equal(out.to(at::kDouble), exact)) << name;
    return;
  }
  const at::Tensor bound = a64.abs().matmul(b64.abs()) * std::ldexp(1.0, -7) + 1e-6;
  EXPECT_LE(((out.to(at::kDouble) - exact).abs() - bound).max().item<double>(), 0.0) << name;
}

}  // namespace rsd::nn
