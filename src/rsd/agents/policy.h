// Policy: what evaluation needs from every algorithm — actions for a batch of observations.
//
//   at::Tensor actions = policy.Act(observations);   // [B, obs_dim] → [B, act_dim], raw units
//   at::Tensor chunk = policy.ActChunk(observations); // [B, K, act_dim]: K actions to run open-loop
#pragma once

#include <ATen/core/Tensor.h>

namespace rsd::agents {

class Policy {
 public:
  virtual ~Policy() = default;
  virtual at::Tensor Act(const at::Tensor& observations) = 0;
  // The next actions to execute open-loop, [B, K, act_dim] (K ≥ 1): a planner returns the first
  // K actions of its plan, so evaluation replans only every K steps. Default: K = 1, Act().
  virtual at::Tensor ActChunk(const at::Tensor& observations) { return Act(observations).unsqueeze(1); }
};

}  // namespace rsd::agents
