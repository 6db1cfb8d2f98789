// CODAC (Ma et al., NeurIPS 2021): Conservative Offline Distributional Actor-Critic, the paper's
// strongest risk-averse model-free baseline (BASELINES.md §6; reference JasonMa2016/CODAC,
// distributional/codac.py, networks.py, risks.py, dsac.py).
//
// Critics: two quantile critics Z_k(s, a; τ) (CODAC's IQN QuantileMlp, or a fixed-midpoint QR
// head as a CPU variant), Polyak targets. Fractions per sample (IQN: random masses p_i, read at
// midpoints τ̂_i). Distributional TD target y_j = r + γ(1−d)·[min_k Z̄_k(s', a'; τ̂'_j) − α log π̄(a'|s')]
// with a' from the Polyak-averaged *target* policy (codac.py:225), loss Σ_j p'_j ρ_{τ̂_i}(y_j − Z_k)
// averaged over i and the batch. Conservative penalty per critic on one random quantile index m
// per batch: E_s[log Σ_j exp(Z_k(s, a_j; τ̂_m) − log μ(a_j))] − E_D[mean_i Z_k(s, a; τ̂_i)] with 10
// actions each from U[−1, 1]^A, π(·|s), π(·|s') at s; weight ω (min_z_weight), Lagrange with gap
// `lag` when ≥ 0. Actor (after the critic step): E[α log π(ã|s) − min_k Σ_i w(τ̂_i) p_i Z_k(s, ã; τ̂_i)]
// with CVaR distortion weights w = 1{τ < α}/α clamped to 5 (risks.py), or w = 1 (neutral).
#pragma once

#include <memory>
#include <string>

#include "rsd/agents/offline/offline_agent.h"
#include "rsd/core/config.h"

namespace rsd::agents::baselines {

struct CodacOptions {
  int64_t hidden = 256;
  double actor_lr = 3e-5, critic_lr = 3e-4;  // CODAC README / train_offline.py defaults
  double gamma = 0.99, tau = 5e-3;
  int64_t quantiles = 32;    // N (and N' for the targets)
  int64_t embedding = 64;    // cosine features k = 1..64 (networks.py)
  std::string critic = "iqn";  // iqn (faithful) | qr (fixed midpoints: the CPU variant, BASELINES.md §6.5)
  int n_actions = 10;        // num_random
  // The units of log π and the box of the penalty's uniform actions (conservative_penalty.h):
  // the references' values by default; they matter only where the action bounds are not ±1.
  bool entropy_in_env_units = true;           // CODAC repo sac/model.py:113
  std::string penalty_uniform_box = "reference";  // U(−1, 1)^A in env units: sac/cql.py:174, codac.py:240
  double min_z_weight = 10.0;  // ω
  double lagrange_gap = 10.0;  // `lag`; < 0: the fixed weight ω without Lagrange
  double alpha = 0.2;          // entropy temperature, fixed unless auto_alpha (reference --entropy)
  bool auto_alpha = false;
  double target_entropy = -3.0;  // hard-coded −3 in the reference (the −A value is overwritten)
  std::string risk = "cvar:0.1";  // cvar:α (CODAC-C) or mean (CODAC-N)
  double risk_weight_clamp = 5.0;  // risks.py clamps the CVaR distortion derivative at 5
  bool target_policy = true;       // next actions from the Polyak-averaged policy (codac.py:225)
};

CodacOptions ReadCodacOptions(core::Config& config);

std::unique_ptr<offline::OfflineAgent> MakeCodac(const offline::AgentSpec& spec, const CodacOptions& options,
                                                 uint64_t seed);

}  // namespace rsd::agents::baselines
