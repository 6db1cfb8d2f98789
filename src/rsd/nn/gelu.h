// TanhGelu: GELU with the tanh approximation, y = ½x(1 + tanh(√(2/π)(x + 0.044715x³))), the
// activation of the DiT's MLPs (Peebles & Xie; the planner and critic both use it).
//
// Same function as torch::gelu(x, "tanh"), computed a faster way: ½(1 + tanh u) = σ(2u), so
// y = x·σ(2u) needs one exponential, evaluated by a branch-free polynomial the compiler
// vectorises (AVX2 where the CPU has it). LibTorch 1.13's own tanh-GELU ran at ~330 M
// elements/s on our 2-core machine — about half the time of the matrix product that feeds it
// (bench/kernels_bench.cc); this one is several times faster, and agrees with torch::gelu to
// a few float ulps (tests/model/gelu_test.cc). Differentiable once (autograd backward is the exact
// derivative); float32 only — other dtypes fall back to torch::gelu.
//
//   at::Tensor y = rsd::nn::TanhGelu(x);
#pragma once

#include <ATen/ATen.h>

namespace rsd::nn {

at::Tensor TanhGelu(const at::Tensor& x);

}  // namespace rsd::nn
