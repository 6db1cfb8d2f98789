// The conservative penalty CQL and CODAC share (BASELINES.md §2.1, §6.1): n actions per state of
// each kind — uniform over a box, from π(·|s) and from π(·|s') — all scored at s, combined in an
// importance-weighted log-sum-exp; and its weight, fixed (ω) or the Lagrange form α′·(ω·gap − τ)
// with α′ = exp(log α′) ∈ [0, 1e6] trained to maximise it.
//
//   PenaltyDensity d = MakePenaltyDensity(spec, /*entropy_in_env_units=*/true, "reference");
//   PenaltyActions p = DrawPenaltyActions(*actor, b.obs, b.next_obs, 10, d, generator);
//   at::Tensor lse = ImportanceLogSumExp(p, q(p.states, p.uniform), q(p.states, p.policy),
//                                        q(p.states, p.policy_next), 1.0);   // [B, 1]
#pragma once

#include <ATen/core/Generator.h>
#include <ATen/core/Tensor.h>
#include <torch/nn/module.h>
#include <torch/optim/adam.h>

#include <memory>
#include <string>
#include <vector>

#include "rsd/agents/offline/networks.h"
#include "rsd/agents/offline/offline_agent.h"

namespace rsd::agents::offline {

// Where the penalty's actions and densities live. Agents work on unit actions (a = c + h·u, u in
// [−1, 1]^A); the references work in the environment's units, which differ where the bounds are not
// ±1 (risky-pointmass: ±0.1). Two reference choices then move numbers (BASELINES.md §2.1):
// - entropy units: the references' tanh-Gaussian measures log π of the *environment* action
//   (CODAC repo sac/model.py:113 subtracts log(action_scale)), so log π = log π_unit − A·log h.
//   The shift is a constant, but it enters the entropy bonus of the soft backup: with α = 0.2 and
//   h = 0.1 it is −0.92 per step, which decides whether living on beats reaching a terminal goal.
// - the uniform actions: the references draw them from U(−1, 1)^A in environment units whatever
//   the bounds (sac/cql.py:174, distributional/codac.py:240), with density 0.5^A; "actions" draws
//   them over the action bounds instead. With bounds ±1 both choices coincide.
struct PenaltyDensity {
  double uniform_low = -1.0, uniform_high = 1.0;  // the uniform actions' box, unit coordinates
  double log_density_shift = 0.0;  // added to a unit-coordinate log-density: the agent's entropy units
};
// The one check of a uniform-box name; `key` names the setting in the error (e.g. cql.penalty_uniform_box).
void CheckPenaltyUniformBox(const std::string& key, const std::string& value);
// entropy_in_env_units: the references' log π (true) or that of the unit action (false).
// uniform_box: "reference" (U(−1, 1)^A in environment units) or "actions" (the action bounds).
PenaltyDensity MakePenaltyDensity(const AgentSpec& spec, bool entropy_in_env_units, const std::string& uniform_box);

// The sampled actions, rows state-major ([B·n, ·]); no gradient flows through them (CORL).
struct PenaltyActions {
  int64_t batch = 0, n = 0;
  at::Tensor states;                        // [B·n, D]: each s repeated n times
  at::Tensor uniform, policy, policy_next;  // [B·n, A]
  at::Tensor log_pi, log_pi_next;           // [B·n, 1]: their log-densities under π
  double log_uniform = 0;                   // the uniform actions' log-density
};
// Log-densities are in the units `density` names (the same as the agent's entropy).
// `rows`: where obs sits in a global batch (the draws cover all of it; nn/row_draws.h).
PenaltyActions DrawPenaltyActions(TanhGaussianActorImpl& actor, const at::Tensor& obs, const at::Tensor& next_obs,
                                  int64_t n, const PenaltyDensity& density, at::Generator& generator,
                                  const core::RowSlice& rows = {});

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
  // `peers`: the gradient is averaged over the processes of a data-parallel run first.
  void Step(BatchPeers* peers = nullptr);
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
