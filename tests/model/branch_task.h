// The controlled task behind the paper's central claim: from the same start state half of the
// episodes go right with a safe return (N(0, 0.05²)) and half go left with a higher mean but a heavy
// lower tail (+0.4 w.p. 0.8, −1.0 w.p. 0.2; mean 0.12, CVaR_0.1 −1.0).
#pragma once

#include "rsd/agents/rs_diffuser/options.h"
#include "rsd/core/rng.h"
#include "rsd/data/offline_dataset.h"

namespace rsd::testing {

constexpr int kBranchLength = 8;

// obs = (x, y): x moves by 0.125·a with a = +1 (safe branch) or −1 (risky branch); y = t / length.
// The only reward arrives at the final (terminal) step.
inline data::OfflineDataset BranchDataset(uint64_t seed, int episodes) {
  core::Rng rng(seed);
  data::OfflineDataset d;
  d.obs_dim = 2;
  d.act_dim = 1;
  for (int e = 0; e < episodes; ++e) {
    const bool safe = e % 2 == 0;
    const float a = safe ? 1.0F : -1.0F;
    const double final_reward = safe ? 0.05 * rng.Normal() : (rng.Bernoulli(0.8) ? 0.4 : -1.0);
    float x = 0.0F;
    for (int t = 0; t < kBranchLength; ++t) {
      d.observations.push_back(x);
      d.observations.push_back(static_cast<float>(t) / kBranchLength);
      d.actions.push_back(a);
      const bool last = t + 1 == kBranchLength;
      d.rewards.push_back(last ? static_cast<float>(final_reward) : 0.0F);
      d.terminals.push_back(last ? 1 : 0);
      d.timeouts.push_back(0);
      x += 0.125F * a;
    }
  }
  d.metadata["act_low"] = "-1";
  d.metadata["act_high"] = "1";
  return d;
}

// A small model that trains in seconds on 2 cores.
inline agents::RsDiffuserOptions SmallOptions(int64_t steps) {
  agents::RsDiffuserOptions o;
  o.model.horizon = kBranchLength;
  o.model.planner_d_model = 64;
  o.model.planner_depth = 2;
  o.model.planner_heads = 4;
  o.model.critic_d_model = 64;
  o.model.critic_depth = 1;
  o.model.critic_heads = 4;
  o.model.quantiles = 32;
  o.model.gamma = 1.0;
  o.model.kappa = 0.02;  // small against the return spread, so the critic learns quantiles (critic_test)
  o.model.invdyn.hidden = 64;
  o.train.steps = steps;
  o.train.batch = 64;
  o.train.lr = 1e-3;
  o.train.ema_decay = 0.99;
  o.train.log_every = 50;
  o.train.checkpoint_every = steps;
  o.train.seed = 0;
  o.train.threads = 1;
  return o;
}

}  // namespace rsd::testing
