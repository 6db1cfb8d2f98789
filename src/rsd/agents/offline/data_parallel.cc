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
  std::vector<at::Tensor> parameters;
  for (const torch::optim::OptimizerParamGroup& g : optimizer.param_groups()) {
    for (const at::Tensor& p : g.params()) parameters.push_back(p);
  }
  if (!averager) {
    averager = std::make_unique<distributed::GradientAverager>(group_, kBucketMiB);
    averager->AddGroup(parameters);
  }
  // A parameter this loss does not reach has no gradient on any rank (the ranks run the same
  // graph); Adam skips it, so it must stay without one rather than become zeros, which Adam's
  // momentum would still move.
  std::vector<bool> missing(parameters.size());
  for (size_t i = 0; i < parameters.size(); ++i) missing[i] = !parameters[i].grad().defined();
  averager->Average({1.0}, {});
  for (size_t i = 0; i < parameters.size(); ++i) {
    if (missing[i]) parameters[i].mutable_grad().reset();
  }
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
