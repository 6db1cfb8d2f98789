// TanhGelu: GELU with the tanh approximation, y = ½x(1 + tanh(√(2/π)(x + 0.044715x³))), the
// activation of the DiT's MLPs (Peebles & Xie; the planner and critic both use it).
//
// Same function as torch::gelu(x, "tanh"), computed a faster way: ½(1 + tanh u) = σ(2u), so
// y = x·σ(2u) needs one exponential, evaluated by a branch-free polynomial the compiler
// vectorises (AVX2 where the CPU has it). LibTorch 1.13's own tanh-GELU ran at ~350 M
// elements/s on our 2-core machine — about 40 % of the time of the matrix product that feeds it
// (bench/kernels_bench.cc); this one is 1.5× faster forward and backward, accurate to a few float
// rounding units where LibTorch's float formula cancels for x ≪ 0 (tests/model/gelu_test.cc).
// Differentiable once (autograd backward is the exact derivative); float32 on the CPU only —
// anything else falls back to torch::gelu.
//
//   at::Tensor y = rsd::nn::TanhGelu(x);
#pragma once

#include <ATen/ATen.h>

#include <cstdint>

namespace rsd::nn {

at::Tensor TanhGelu(const at::Tensor& x);

// The same function on raw float arrays (the fused inference path): y[i] = gelu(x[i]), and
// dx[i] = g[i]·gelu'(x[i]). AVX2 where the CPU has it; y may alias x, dx may alias g.
void TanhGeluInto(const float* x, float* y, int64_t n);
void TanhGeluBackwardInto(const float* x, const float* g, float* dx, int64_t n);

}  // namespace rsd::nn
