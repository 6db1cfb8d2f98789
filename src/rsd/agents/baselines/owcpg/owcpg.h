// OWCPG: WCPG (Tang, Zhang, Salakhutdinov, CoRL 2019) trained offline on a fixed dataset, the way
// the RS-Diffuser paper uses it as a baseline (BASELINES.md §4; no offline paper or code exists,
// the third-party tf_agents WcpgAgent was read for its structure, with its known errors avoided).
//
// Critic: a Gaussian return Z(s, a, α) ~ N(Q, Υ): one MLP on [s, a, α] with two heads, mean Q and
// variance Υ = softplus + 1e-6. Moment targets (Tamar et al. 2016), a' = π̄(s', α):
//   Q_tgt = r + γ(1−d)·Q̄(s', a'),
//   Υ_tgt = r² + 2γ(1−d)·r·Q̄(s', a') + γ²(1−d)·(Ῡ(s', a') + Q̄(s', a')²) − Q̄(s, a)²,
// with Q̄(s, a) the target critic's mean at the data pair (not Q_tgt², which would drop the
// reward's own variance). Critic loss (owcpg.critic_loss): "w2" the 2-Wasserstein distance of the
// two Gaussians (Q − Q_tgt)² + (√Υ − √max(Υ_tgt, 0))² [the paper, as recalled]; "moments"
// (Q − Q_tgt)² + (Υ − Υ_tgt)² (unbiased, no clamp). Actor: a deterministic tanh policy π(s, α)
// conditioned on the risk level, maximising E_{s, α ~ U(α_min, 1]} CVaR_α = Q − φ(Φ⁻¹(α))/α · √Υ
// through the critic (DDPG-style); Polyak targets. Optional [ours] behaviour cloning
// λ‖π(s, α) − a‖² (owcpg.bc_weight, 0 = off; a run with it is its own row). Evaluation at the
// run's risk level (default cvar:0.1), which `rsd eval --risk cvar:α` may change: one trained
// model serves every level.
#pragma once

#include <memory>
#include <string>

#include "rsd/agents/offline/offline_agent.h"
#include "rsd/core/config.h"

namespace rsd::agents::baselines {

struct OwcpgOptions {
  int64_t hidden = 256;  // 2 hidden layers, actor and critic [ours: none published]
  double actor_lr = 1e-4, critic_lr = 3e-4;
  double gamma = 0.99, tau = 0.005;
  double alpha_min = 0.01;  // risk levels sampled from U(alpha_min, 1] per transition
  std::string critic_loss = "w2";  // w2 | moments
  double bc_weight = 0.0;          // [ours] TD3+BC-style term; 0 = the baseline as published
  double grad_clip = 10.0;         // critic and actor gradient-norm clip; 0 = off
  std::string risk = "cvar:0.1";   // the level the evaluation acts at
};

OwcpgOptions ReadOwcpgOptions(core::Config& config);

std::unique_ptr<offline::OfflineAgent> MakeOwcpg(const offline::AgentSpec& spec, const OwcpgOptions& options,
                                                 uint64_t seed);

}  // namespace rsd::agents::baselines
