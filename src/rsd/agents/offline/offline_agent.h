// OfflineAgent: what the shared offline trainer (offline_trainer.h) and `rsd eval` need from every
// model-free baseline (CQL, CODAC, …). An agent owns its networks, optimizers and random stream;
// the trainer owns the loop, the log, checkpoints and resume. Agents work on unit actions in
// [−1, 1]^A and raw observations; Act() maps the chosen unit action back to environment units.
//
//   std::unique_ptr<OfflineAgent> agent = MakeBaseline("cql", spec, config, seed);
//   LossLog log = agent->Update(sampler.Sample(256, rng));   // one gradient step
//   at::Tensor a = agent->Act(observations);                  // [B, obs_dim] → [B, act_dim], raw units
#pragma once

#include <ATen/core/Generator.h>
#include <ATen/core/Tensor.h>
#include <torch/nn/module.h>
#include <torch/optim/optimizer.h>

#include <string>
#include <utility>
#include <vector>

#include "rsd/agents/offline/transition_sampler.h"
#include "rsd/agents/policy.h"

namespace rsd::agents::offline {

// The task an agent is built for: dimensions and the environment's action bounds.
struct AgentSpec {
  int obs_dim = 0, act_dim = 0;
  double act_low = -1.0, act_high = 1.0;
};

// Named scalars of one update, in a fixed order (they become train_log.csv's columns).
using LossLog = std::vector<std::pair<std::string, double>>;

class OfflineAgent : public Policy {
 public:
  explicit OfflineAgent(const AgentSpec& spec) : spec_(spec) {}
  // One gradient step of every network on one batch.
  virtual LossLog Update(const TransitionBatch& batch) = 0;
  // Every module whose state a checkpoint holds (targets included), by stable names.
  virtual std::vector<std::pair<std::string, torch::nn::Module*>> Modules() = 0;
  virtual std::vector<std::pair<std::string, torch::optim::Optimizer*>> Optimizers() = 0;
  virtual at::Generator& generator() = 0;
  // The risk measure the agent acts for (e.g. "cvar:0.1", "mean"); fixed at training time for
  // every baseline except those conditioned on a risk level.
  virtual std::string risk() const = 0;
  // Agents conditioned on a risk level (OWCPG) act for any level they were trained on: SetRisk
  // changes the level evaluation acts at. The others refuse (their risk is fixed at training).
  virtual bool risk_conditioned() const { return false; }
  virtual void SetRisk(const std::string& spec);
  const AgentSpec& spec() const { return spec_; }

  // Deterministic evaluation actions in environment units.
  at::Tensor Act(const at::Tensor& observations) override;

 protected:
  // Unit actions [B, act_dim] in [−1, 1] for raw observations [B, obs_dim].
  virtual at::Tensor ActUnit(const at::Tensor& observations) = 0;

 private:
  AgentSpec spec_;
};

}  // namespace rsd::agents::offline
