#include "rsd/agents/offline/data_parallel.h"

#include <torch/torch.h>

namespace rsd::agents::offline {
namespace {

// Gradients travel in buckets of this size, all in flight together (the presets' networks are one
// bucket each).
constexpr double kBucketMiB = 4.0;

}  // namespace

void GroupPeers::AverageGradients(torch::optim::Optimizer& optimizer) {
  std::unique_ptr<distributed::GradientAverager>& averager = averagers_[&optimizer];
  if (!averager) {
    std::vector<at::Tensor> parameters;
    for (const torch::optim::OptimizerParamGroup& g : optimizer.param_groups()) {
      for (const at::Tensor& p : g.params()) parameters.push_back(p);
    }
    averager = std::make_unique<distributed::GradientAverager>(group_, kBucketMiB);
    // Every rank runs the agent's same update graph: a parameter this loss does not reach has no
    // gradient on any rank and must stay without one (Adam skips it; zeros would still move it
    // through its momentum).
    averager->AddGroup(std::move(parameters), /*same_graph=*/true);
  }
  averager->Average({1.0}, {});
}

std::vector<double> GroupPeers::MeanOverRanks(const std::vector<double>& local) {
  at::Tensor sums = torch::tensor(local, torch::kFloat64);
  std::vector<at::Tensor> tensors = {sums};
  group_.SumInPlace(tensors);
  std::vector<double> out(local.size());
  const double world = group_.world_size();
  for (size_t i = 0; i < local.size(); ++i) out[i] = tensors[0][static_cast<int64_t>(i)].item<double>() / world;
  return out;
}

}  // namespace rsd::agents::offline
