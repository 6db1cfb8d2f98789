// GroupPeers: the BatchPeers (offline_agent.h) of a data-parallel baseline run over a
// distributed::ProcessGroup — gradients averaged per optimizer step, scalars averaged on request.
//
// A baseline's update takes several optimizer steps in sequence (critic, then actor on the updated
// critic, temperature, Lagrange weight), each on a loss through the networks as they stand, so
// gradients cannot be averaged once per update as RS-Diffuser's are: every step averages its own
// optimizer's gradients, a collective call per optimizer step (3–4 per update), each a few hundred
// kilobytes at the presets' sizes.
//
//   GroupPeers peers(*group);
//   agent->SetPeers(&peers);
//   agent->Update(batch.Rows(rank * local, local));
#pragma once

#include <map>
#include <memory>
#include <vector>

#include "rsd/agents/offline/offline_agent.h"
#include "rsd/distributed/gradient_averager.h"
#include "rsd/distributed/process_group.h"

namespace rsd::agents::offline {

class GroupPeers : public BatchPeers {
 public:
  explicit GroupPeers(distributed::ProcessGroup& group) : group_(group) {}
  void AverageGradients(torch::optim::Optimizer& optimizer) override;
  std::vector<double> MeanOverRanks(const std::vector<double>& local) override;

 private:
  distributed::ProcessGroup& group_;
  // One averager (and buffer) per optimizer, made at its first step.
  std::map<const torch::optim::Optimizer*, std::unique_ptr<distributed::GradientAverager>> averagers_;
};

}  // namespace rsd::agents::offline
