// O-RAAC (Urpí, Curi, Krause, ICLR 2021): Offline Risk-Averse Actor-Critic (BASELINES.md §5;
// reference nuria95/O-RAAC, oraaclib/agent/ORAAC.py and oraaclib/util/neural_networks/).
//
// Behaviour model: a BCQ-style VAE (offline/behavior_vae.h) with the reference's early stop.
// Actor: a perturbation ξ_φ(s, â) → 400 → 300 → A on the VAE's action â (detached):
// a = clip(â + λ·tanh(ξ_φ(s, â)), ±1) in unit actions. Critic: one IQN network (no twin) —
// f_s(s) and f_a(a) (trunk wide each), f_sa([f_s, f_a]) → embedding, cosine features
// cos(π·i·τ), i = 0..embedding−1 → embedding, then (f_sa ⊙ f_τ) → 32 → 1, ReLU throughout.
// Critic loss (every step): τ ~ U(0, 1)^N shared by the batch, y_j = r + γ(1−d)·Z̄(s', a'; τ'_j)
// with a' from the target actor on a fresh VAE sample at s', quantile Huber (κ = 1) averaged over
// b, i, j. Actor loss (every `policy_every` steps): −E_s mean_k Z(s, a(s); τ_k), τ_k ~ U(0, α)^K —
// a Monte Carlo CVaR_α (or U(0, 1) for `mean`). Targets Polyak-averaged on the actor's steps.
// Evaluation: â = decode(s, z = 0), then the deterministic perturbation.
#pragma once

#include <memory>
#include <string>

#include "rsd/agents/offline/offline_agent.h"
#include "rsd/core/config.h"

namespace rsd::agents::baselines {

struct OraacOptions {
  double actor_lr = 1e-4, critic_lr = 1e-3, vae_lr = 1e-3;  // Params_*.json; VAE: Adam's default
  double gamma = 0.99, tau = 0.005;  // hopper: 0.9 and 0.05 (Params_hopper_*.json)
  int64_t trunk = 256;               // f_s and f_a widths (hopper 128)
  int64_t embedding = 16;            // cosine features and f_sa width
  int64_t head = 32;                 // the [32] layer before the output
  int64_t actor_hidden1 = 400, actor_hidden2 = 300;
  int64_t vae_hidden = 750;
  int64_t quantiles = 32;      // N (critic)
  int64_t actor_quantiles = 8;  // K (actor's CVaR sample)
  double lambda = 0.25;        // perturbation range λ (cheetah-medium 0.5)
  int64_t policy_every = 2;    // policy_update_freq = TARGET_UPDATE_FREQUENCY (ORAAC.py)
  std::string risk = "cvar:0.1";  // cvar:α or mean
  bool vae_early_stop = true;  // the reference's stop rule (ORAAC.py:104-121)
};

OraacOptions ReadOraacOptions(core::Config& config);

std::unique_ptr<offline::OfflineAgent> MakeOraac(const offline::AgentSpec& spec, const OraacOptions& options,
                                                 uint64_t seed);

}  // namespace rsd::agents::baselines
