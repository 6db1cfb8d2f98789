// FusedQuantileCritic: QuantileCritic's forward and its input gradient on the fused DiT path
// (rsd/nn/fused_dit.h) — what guidance computes at every denoising step: the quantiles z_φ(x^k, k)
// and ∇_x Σ_i w_i z_i for a risk measure's weights w (paper eq. 9–11), without autograd and without
// any weight gradient. Same results as the LibTorch module within float rounding
// (tests/model/fused_dit_test.cc); bound to the module's own tensors, so it follows training.
//
//   rsd::critic::FusedQuantileCritic fused(*critic);                 // after Supported(*critic)
//   at::Tensor z = fused.Quantiles(x_t, t);                           // [B, N] ascending
//   at::Tensor g = fused.WeightedGradient(x_t, t, measure.Weights(N)); // [B, T, D]
#pragma once

#include <ATen/core/Tensor.h>

#include <vector>

#include "rsd/critic/quantile_critic.h"
#include "rsd/nn/fused_dit.h"

namespace rsd::critic {

class FusedQuantileCritic {
 public:
  static bool Supported(const QuantileCriticImpl& critic);
  explicit FusedQuantileCritic(const QuantileCriticImpl& critic);

  int64_t quantiles() const { return quantiles_; }
  // x [B, T, D], t [B] → z [B, N], as critic->forward(x, t).
  at::Tensor Quantiles(const at::Tensor& x, const at::Tensor& t);
  // ∇_x Σ_i weights_i·z_i(x, t) → [B, T, D] (every frame; the caller zeroes the conditioned one).
  // With `objective`, also writes Σ_i weights_i·z_i per plan [B].
  at::Tensor WeightedGradient(const at::Tensor& x, const at::Tensor& t, const std::vector<double>& weights,
                              at::Tensor* objective = nullptr);

 private:
  // The forward for `batch` plans, recording what the backward needs; leaves raw head outputs in raw_.
  void Forward(const at::Tensor& x, const at::Tensor& t, nn::DitTape* tape);

  bool monotone_;
  int64_t quantiles_;
  nn::FusedDitTrunk trunk_;
  std::vector<nn::PackedLinear> head_;  // fc0 … fcL, mish between them
  int64_t batch_ = 0;
  nn::DitTape tape_;
  std::vector<float> h_, c_, raw_, grad_raw_, grad_head_, grad_h_;  // grad_raw_/grad_head_ alternate in the head's backward
  std::vector<std::vector<float>> head_inputs_, head_pre_;  // per head layer: its input, and pre-mish output
  std::vector<int64_t> order_;                              // [B, N] sort permutation of raw_
};

}  // namespace rsd::critic
