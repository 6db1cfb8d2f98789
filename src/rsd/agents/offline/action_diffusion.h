// ActionDiffusion: a DDPM over unit actions conditioned on the state — the policy of Diffusion-QL
// (Wang, Hunt, Zhou, ICLR 2023; reference Zhendong-Wang/Diffusion-Policies-for-Offline-RL,
// agents/diffusion.py, agents/helpers.py, agents/model.py) and UDAC's behaviour model
// (BASELINES.md §3, §7).
//
// Schedule: the reference's discrete "vp" betas, β_t = 1 − exp(−β_min/T − ½(β_max − β_min)(2t − 1)/T²),
// t = 1..T (helpers.py vp_beta_schedule). ε-network: a sinusoidal embedding of the integer step
// (16 features) → Linear 32 → Mish → Linear 16, concatenated with a_t and s, then 3 × 256 Mish
// layers → A (model.py MLP). Training: L_bc = E‖ε − ε_θ(√ᾱ_t a + √(1 − ᾱ_t) ε, t, s)‖² with t
// uniform over the T steps. Sampling: x_T ~ N(0, I); each reverse step predicts
// x̂_0 = √(1/ᾱ_t)·x_t − √(1/ᾱ_t − 1)·ε_θ, clips it to [−1, 1], and draws from the posterior
// q(x_{t−1} | x_t, x̂_0) (no noise at the last step); the result is clamped to [−1, 1].
// Gradients flow through every reverse step unless the caller holds a NoGradGuard (Diffusion-QL's
// actor loss needs them).
//
//   ActionDiffusion policy(ActionDiffusionOptions{obs_dim, act_dim});
//   at::Tensor bc = policy->Loss(obs, actions, generator);   // scalar
//   at::Tensor a = policy->Sample(obs, generator);           // [B, A] in [−1, 1]
#pragma once

#include <ATen/core/Generator.h>
#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

#include "rsd/core/row_slice.h"
#include "rsd/nn/mlp.h"

namespace rsd::agents::offline {

struct ActionDiffusionOptions {
  int64_t obs_dim = 1, act_dim = 1;
  int64_t hidden = 256;
  int hidden_layers = 3;
  int64_t steps = 5;                     // T (main.py: n_timesteps 5)
  double beta_min = 0.1, beta_max = 10.0;  // vp_beta_schedule's constants
  int64_t time_dim = 16;                 // t_dim of model.py
};

class ActionDiffusionImpl : public torch::nn::Module {
 public:
  explicit ActionDiffusionImpl(const ActionDiffusionOptions& options);
  // The ε-prediction loss L_bc on a batch of (s, a): a scalar. `rows`, here and in Sample: where
  // the batch sits in a global batch (the draws cover all of it; nn/row_draws.h).
  at::Tensor Loss(const at::Tensor& obs, const at::Tensor& actions, at::Generator& generator,
                  const core::RowSlice& rows = {});
  // One action per state through the full reverse chain: [B, D] → [B, A].
  at::Tensor Sample(const at::Tensor& obs, at::Generator& generator, const core::RowSlice& rows = {});
  // ε_θ(x_t, t, s) for integer steps t [B] in 0..T−1.
  at::Tensor Epsilon(const at::Tensor& noisy, const at::Tensor& step, const at::Tensor& obs);
  const ActionDiffusionOptions& options() const { return options_; }

 private:
  ActionDiffusionOptions options_;
  torch::nn::Linear time1_{nullptr}, time2_{nullptr};
  nn::Mlp body_{nullptr};
  // Schedule tables, one entry per step (buffers, so they follow the module's dtype).
  at::Tensor sqrt_alpha_bar_, sqrt_one_minus_alpha_bar_, sqrt_recip_alpha_bar_, sqrt_recip_minus_one_;
  at::Tensor posterior_mean_x0_, posterior_mean_xt_, posterior_log_variance_;
};
TORCH_MODULE(ActionDiffusion);

}  // namespace rsd::agents::offline
