// Inverse dynamics a_t = f_ψ(s_t, s_{t+1}): decodes the planner's next state into an action
// (paper §4.2, eq. 5). Two variants, chosen by `kind`:
//   mlp        a deterministic MLP with tanh output, trained by MSE (eq. 5)
//   diffusion  a small DDPM over actions conditioned on (s_t, s_{t+1}) (the paper's setup: 10 steps)
// Both work in normalized states and unit actions a ∈ [−1, 1]^A (the agent maps its bounds).
//
//   auto f = rsd::dynamics::MakeInverseDynamics(options, obs_dim, act_dim);
//   at::Tensor loss = f->Loss(s, s_next, a, mask, generator);
//   at::Tensor a_hat = f->Predict(s, s_next, generator);     // [B, A] in [−1, 1]
#pragma once

#include <ATen/core/Generator.h>
#include <ATen/core/Tensor.h>
#include <torch/nn/module.h>

#include <memory>
#include <string>
#include <vector>

#include "rsd/core/row_slice.h"

namespace rsd::dynamics {

struct InverseDynamicsOptions {
  std::string kind = "mlp";  // mlp | diffusion
  int64_t hidden = 256;
  int hidden_layers = 2;
  int diffusion_steps = 10;  // for kind = diffusion
};

class InverseDynamics {
 public:
  virtual ~InverseDynamics() = default;
  // Masked regression/denoising loss; mask [B] is 1 where s_next is a real successor. `rows`: the
  // rows of a global batch these are (random draws cover the whole batch; see core/row_slice.h).
  virtual at::Tensor Loss(const at::Tensor& s, const at::Tensor& s_next, const at::Tensor& action,
                          const at::Tensor& mask, at::Generator& generator, const core::RowSlice& rows = {}) = 0;
  virtual at::Tensor Predict(const at::Tensor& s, const at::Tensor& s_next,
                             at::Generator& generator) = 0;
  // The learned weights, for optimizers and checkpoints.
  virtual std::shared_ptr<torch::nn::Module> module() = 0;
};

// The diffusion variant's ᾱ_0 = 1, ᾱ_1 … ᾱ_K: the discrete variance-preserving schedule
// β_k = 1 − exp(−β_min/K − ½(β_max − β_min)(2k − 1)/K²), β_min = 0.1, β_max = 10 (Diffusion-QL's
// "vp" schedule for short action chains), so ᾱ_K = exp(−β_min − ½(β_max − β_min)) ≈ 0.0064 for any
// K and the chain's end is the N(0, I) that sampling starts from.
std::vector<double> InverseDynamicsAlphaBars(int steps);

std::unique_ptr<InverseDynamics> MakeInverseDynamics(const InverseDynamicsOptions& options,
                                                     int64_t obs_dim, int64_t act_dim);

}  // namespace rsd::dynamics
