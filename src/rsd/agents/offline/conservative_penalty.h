// The conservative penalty CQL and CODAC share (BASELINES.md §2.1, §6.1): n actions per state of
// each kind — uniform on [−1, 1]^A, from π(·|s) and from π(·|s') — all scored at s, combined in an
// importance-weighted log-sum-exp; and its weight, fixed (ω) or the Lagrange form α′·(ω·gap − τ)
// with α′ = exp(log α′) ∈ [0, 1e6] trained to maximise it.
//
//   PenaltyActions p = DrawPenaltyActions(*actor, b.obs, b.next_obs, 10, generator);
//   at::Tensor lse = ImportanceLogSumExp(p, q(p.states, p.uniform), q(p.states, p.policy),
//                                        q(p.states, p.policy_next), 1.0);   // [B, 1]
#pragma once

#include <ATen/core/Generator.h>
#include <ATen/core/Tensor.h>
#include <torch/nn/module.h>
#include <torch/optim/adam.h>

#include <memory>
#include <vector>

#include "rsd/agents/offline/networks.h"

namespace rsd::agents::offline {

// The sampled actions, rows state-major ([B·n, ·]); no gradient flows through them (CORL).
struct PenaltyActions {
  int64_t batch = 0, n = 0;
  at::Tensor states;                        // [B·n, D]: each s repeated n times
  at::Tensor uniform, policy, policy_next;  // [B·n, A]
  at::Tensor log_pi, log_pi_next;           // [B·n, 1]: their log-densities under π
  double log_uniform = 0;                   // log 0.5^A, the uniform actions' density
};
PenaltyActions DrawPenaltyActions(TanhGaussianActorImpl& actor, const at::Tensor& obs, const at::Tensor& next_obs,
                                  int64_t n, at::Generator& generator);

// T·log Σ_j exp((value(s, a_j) − log μ(a_j)) / T) over the 3n actions of each state → [B, 1].
// The values are [B·n, 1], in the order the actions were drawn.
at::Tensor ImportanceLogSumExp(const PenaltyActions& actions, const at::Tensor& uniform_values,
                               const at::Tensor& policy_values, const at::Tensor& policy_next_values,
                               double temperature);

// The penalty's weight. lagrange_gap < 0: the fixed weight ω; ≥ 0: α′·(ω·gap − τ).
class PenaltyWeight {
 public:
  PenaltyWeight(double weight, double lagrange_gap, double lr);
  // The critic-loss term of one critic's gap (α′ detached); accumulates α′'s own loss.
  at::Tensor Term(const at::Tensor& gap);
  // One Adam step on α′ from the terms since the last step (Lagrange form only), then resets.
  void Step();
  // α′ for the log (ω when the weight is fixed).
  double LogValue() const;
  torch::nn::Module& module() { return *module_; }
  torch::optim::Adam& optimizer() { return *optimizer_; }

 private:
  double weight_, gap_;
  at::Tensor log_alpha_prime_;
  at::Tensor loss_, alpha_prime_;
  std::shared_ptr<torch::nn::Module> module_;
  std::unique_ptr<torch::optim::Adam> optimizer_;
};

// The parameters of two modules in one list (twin critics share one optimizer).
std::vector<at::Tensor> JoinParameters(const torch::nn::Module& a, const torch::nn::Module& b);

}  // namespace rsd::agents::offline
