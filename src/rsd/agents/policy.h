// Policy: what evaluation needs from every algorithm — actions for a batch of observations.
//
//   at::Tensor actions = policy.Act(observations);   // [B, obs_dim] → [B, act_dim], raw units
#pragma once

#include <ATen/core/Tensor.h>

namespace rsd::agents {

class Policy {
 public:
  virtual ~Policy() = default;
  virtual at::Tensor Act(const at::Tensor& observations) = 0;
};

}  // namespace rsd::agents
