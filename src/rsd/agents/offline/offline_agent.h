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

// How an agent's update reaches the other processes of a data-parallel run (data_parallel.h).
// Each process holds the rows batch.rows of one global batch. To take the step one process takes
// on the whole batch, an agent
//   1. draws its per-row random numbers for all rows, keeping its own (nn/row_draws.h), so that
//      every process's generator stays the one-process generator;
//   2. averages the gradients between every backward pass and the optimizer step they feed, before
//      any clipping (OfflineAgent::AverageGradients);
//   3. averages over processes any statistic of the whole batch that it divides by
//      (OfflineAgent::MeanOverRanks); means of per-row terms need nothing, the shares being equal.
// Without peers (one process) all of it reduces to the plain computation, bit for bit.
class BatchPeers {
 public:
  virtual ~BatchPeers() = default;
  // grad ← the mean over processes of grad, for every parameter the optimizer steps.
  virtual void AverageGradients(torch::optim::Optimizer& optimizer) = 0;
  // The element-wise mean over processes.
  virtual std::vector<double> MeanOverRanks(const std::vector<double>& local) = 0;
};
// The no-op without peers; what every optimizer step of an update is preceded by.
inline void AverageGradients(BatchPeers* peers, torch::optim::Optimizer& optimizer) {
  if (peers != nullptr) peers->AverageGradients(optimizer);
}

class OfflineAgent : public Policy {
 public:
  explicit OfflineAgent(const AgentSpec& spec) : spec_(spec) {}
  // One gradient step of every network on one batch.
  virtual LossLog Update(const TransitionBatch& batch) = 0;
  // Every module whose state a checkpoint holds (targets included), by stable names.
  virtual std::vector<std::pair<std::string, torch::nn::Module*>> Modules() = 0;
  virtual std::vector<std::pair<std::string, torch::optim::Optimizer*>> Optimizers() = 0;
  virtual at::Generator& generator() = 0;
  // After a checkpoint is loaded: the number of updates taken so far, for an agent whose schedule
  // depends on it but keeps no count in its modules (CQL's behaviour-cloning warm-up).
  virtual void SetCompletedUpdates(int64_t /*updates*/) {}
  // The risk measure the agent acts for (e.g. "cvar:0.1", "mean"); fixed at training time for
  // every baseline except those conditioned on a risk level.
  virtual std::string risk() const = 0;
  // Agents conditioned on a risk level (OWCPG) act for any level they were trained on: SetRisk
  // changes the level evaluation acts at. The others refuse (their risk is fixed at training).
  virtual bool risk_conditioned() const { return false; }
  virtual void SetRisk(const std::string& spec);
  const AgentSpec& spec() const { return spec_; }
  // Data-parallel training: the other processes (null: this process holds the whole batch).
  void SetPeers(BatchPeers* peers) { peers_ = peers; }

  // Deterministic evaluation actions in environment units.
  at::Tensor Act(const at::Tensor& observations) override;

 protected:
  // Unit actions [B, act_dim] in [−1, 1] for raw observations [B, obs_dim].
  virtual at::Tensor ActUnit(const at::Tensor& observations) = 0;
  BatchPeers* peers() const { return peers_; }
  void AverageGradients(torch::optim::Optimizer& optimizer) { offline::AverageGradients(peers_, optimizer); }
  // A scalar statistic of the whole batch from this process's value of it (a mean over its rows).
  at::Tensor MeanOverRanks(const at::Tensor& scalar);

 private:
  AgentSpec spec_;
  BatchPeers* peers_ = nullptr;
};

}  // namespace rsd::agents::offline
