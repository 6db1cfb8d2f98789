#include "rsd/nn/gelu.h"

#include <ATen/Parallel.h>
#include <torch/torch.h>

#include <cstdint>
#include <cstring>

#include "rsd/nn/fast_exp.h"

namespace rsd::nn {
namespace {

constexpr float kSqrtTwoOverPi = 0.7978845608028654F;  // √(2/π)
constexpr float kCubic = 0.044715F;
// Elements per parallel task: large enough that a task costs well over the pool's wake-up.
constexpr int64_t kGrain = 32768;

// σ(2u) for u = √(2/π)(x + 0.044715x³); the argument is clamped where σ is 0 or 1 in float.
// (always_inline: without it GCC keeps these calls out of the AVX2 clones below, and a loop
// with a call in it does not vectorise.)
__attribute__((always_inline)) inline float GateOf(float x) {
  const float minus_two_u = -2.0F * kSqrtTwoOverPi * x * (1.0F + kCubic * x * x);
  // Ternaries rather than std::min/max, which GCC does not inline into the AVX2 clones either.
  const float v = minus_two_u > 87.0F ? 87.0F : (minus_two_u < -87.0F ? -87.0F : minus_two_u);
  return 1.0F / (1.0F + ExpInRange(v));
}

// The loops are compiled three times, for AVX-512, AVX2+FMA and the baseline, and picked at load time.
}  // namespace

__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void TanhGeluInto(const float* x, float* y, int64_t n) {
  for (int64_t i = 0; i < n; ++i) y[i] = x[i] * GateOf(x[i]);
}

// dy/dx = σ + x·σ(1 − σ)·2√(2/π)(1 + 3·0.044715x²), times the incoming gradient.
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void TanhGeluBackwardInto(const float* x, const float* g,
                                                                                float* dx, int64_t n) {
  for (int64_t i = 0; i < n; ++i) {
    const float s = GateOf(x[i]);
    const float du = 2.0F * kSqrtTwoOverPi * (1.0F + 3.0F * kCubic * x[i] * x[i]);
    dx[i] = g[i] * (s + x[i] * s * (1.0F - s) * du);
  }
}

namespace {

at::Tensor GeluForward(const at::Tensor& input) {
  const at::Tensor x = input.contiguous();
  at::Tensor y = at::empty_like(x);
  const float* xp = x.data_ptr<float>();
  float* yp = y.data_ptr<float>();
  at::parallel_for(0, x.numel(), kGrain, [&](int64_t begin, int64_t end) {
    TanhGeluInto(xp + begin, yp + begin, end - begin);
  });
  return y;
}

at::Tensor GeluBackward(const at::Tensor& input, const at::Tensor& grad_output) {
  const at::Tensor x = input.contiguous();
  const at::Tensor g = grad_output.contiguous();
  at::Tensor dx = at::empty_like(x);
  const float* xp = x.data_ptr<float>();
  const float* gp = g.data_ptr<float>();
  float* dp = dx.data_ptr<float>();
  at::parallel_for(0, x.numel(), kGrain, [&](int64_t begin, int64_t end) {
    TanhGeluBackwardInto(xp + begin, gp + begin, dp + begin, end - begin);
  });
  return dx;
}

class TanhGeluFunction : public torch::autograd::Function<TanhGeluFunction> {
 public:
  static at::Tensor forward(torch::autograd::AutogradContext* ctx, const at::Tensor& x) {
    ctx->save_for_backward({x});
    return GeluForward(x);
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad_outputs) {
    const at::Tensor x = ctx->get_saved_variables()[0];
    return {GeluBackward(x, grad_outputs[0])};
  }
};

}  // namespace

at::Tensor TanhGelu(const at::Tensor& x) {
  if (x.scalar_type() != at::kFloat || x.is_complex() || !x.device().is_cpu()) return torch::gelu(x, "tanh");
  if (!(at::GradMode::is_enabled() && x.requires_grad())) return GeluForward(x);
  return TanhGeluFunction::apply(x);
}

}  // namespace rsd::nn
