// QuantileCritic z_φ(x^k, s_t, k): the Monte Carlo distributional critic of RS-Diffuser (paper §4.3).
//
// It reads a (noisy) plan x^k — whose frame 0 is the clean current state s_t, which is how s_t
// conditions it — and the diffusion time k, runs a DiT trunk of its own width and depth, pools the
// frames, and predicts N return quantiles at the midpoints τ_i = (2i−1)/(2N), in the critic's unit
// return scale [−1, 1]. With `monotone` on, the head's N outputs are sorted, so z_1 ≤ … ≤ z_N and
// the risk measures' tail indices always address the true tail (no quantile crossing). Sorting
// was chosen over cumulative softplus increments: the cumulative form couples every quantile to
// all below it, and in our tests its tails converged several times more slowly.
//
//   rsd::critic::QuantileCritic critic(options);
//   at::Tensor z = critic->forward(x_t, t);     // x_t [B, H+1, D], t [B] → z [B, N] ascending
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

#include <utility>

#include "rsd/nn/dit.h"
#include "rsd/nn/mlp.h"

namespace rsd::critic {

struct QuantileCriticOptions {
  nn::DitOptions trunk;   // its own width and depth (in_dim, frames from the task)
  int64_t quantiles = 32;  // N
  bool monotone = true;    // non-crossing quantiles (sorted head outputs)
  // Beyond the paper: a per-frame logit head on the trunk's frame features, trained (by the
  // trainer, model.critic_risky_head) to tell which frames of the clean plan are risky. It only
  // shapes what the trunk encodes; the quantiles and guidance never read it.
  bool frame_flag_head = false;
};

class QuantileCriticImpl : public torch::nn::Module {
 public:
  explicit QuantileCriticImpl(const QuantileCriticOptions& options);
  at::Tensor forward(const at::Tensor& x, const at::Tensor& t);  // → [B, N]
  // The quantiles [B, N] and, with frame_flag_head, the per-frame flag logits [B, H+1] from one
  // trunk pass (undefined tensor without the head).
  std::pair<at::Tensor, at::Tensor> ForwardWithFrameFlags(const at::Tensor& x, const at::Tensor& t);
  const QuantileCriticOptions& options() const { return options_; }
  nn::DitTrunk trunk() const { return trunk_; }

 private:
  QuantileCriticOptions options_;
  nn::DitTrunk trunk_{nullptr};
  nn::Mlp head_{nullptr};
  torch::nn::Linear frame_flag_head_{nullptr};

  at::Tensor Quantiles(const at::Tensor& h, const at::Tensor& c);
};
TORCH_MODULE(QuantileCritic);

// Quantile Huber loss (paper eq. 7–8): (1/N) Σ_i |τ_i − 1{u_i < 0}| · L_κ(u_i), u_i = R − z_i,
// L_κ(u) = ½u²/κ for |u| ≤ κ, |u| − ½κ otherwise; averaged over the batch (or weighted by
// `weights` [B]). predicted [B, N], target [B].
at::Tensor QuantileHuberLoss(const at::Tensor& predicted, const at::Tensor& target, double kappa,
                             const at::Tensor& weights = at::Tensor());

}  // namespace rsd::critic
