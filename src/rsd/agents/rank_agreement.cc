#include "rsd/agents/rank_agreement.h"

#include <torch/torch.h>

#include "rsd/core/checksum.h"
#include "rsd/core/error.h"

namespace rsd::agents {

int64_t DatasetDigest(const data::OfflineDataset& d) {
  uint64_t h = core::Fnv1a64(d.observations.data(), d.observations.size() * sizeof(float));
  h = core::Fnv1a64(d.actions.data(), d.actions.size() * sizeof(float), h);
  h = core::Fnv1a64(d.rewards.data(), d.rewards.size() * sizeof(float), h);
  h = core::Fnv1a64(d.terminals.data(), d.terminals.size(), h);
  return static_cast<int64_t>(h >> 1);
}

int64_t WeightsDigest(const std::vector<const torch::nn::Module*>& modules) {
  uint64_t h = core::kFnvOffsetBasis;
  for (const torch::nn::Module* module : modules) {
    for (const at::Tensor& p : module->parameters()) {
      const at::Tensor c = p.detach().contiguous();
      h = core::Fnv1a64(c.data_ptr(), static_cast<size_t>(c.numel()) * c.element_size(), h);
    }
  }
  return static_cast<int64_t>(h >> 1);
}

int64_t RowsPerRank(int64_t batch, const distributed::ProcessGroup* group) {
  const int world = group != nullptr ? group->world_size() : 1;
  RSD_CHECK(batch % world == 0, "train.batch ({}) must split evenly between the {} processes; choose a multiple of {}",
            batch, world, world);
  return batch / world;
}

void CheckRanksAgree(distributed::ProcessGroup& group, const JobFacts& f) {
  group.CheckAgree("the number of processes", group.world_size());
  group.CheckAgree("the training seed", f.seed);
  group.CheckAgree("train.steps", f.steps);
  group.CheckAgree("train.batch", f.batch);
  group.CheckAgree("the step training starts from (the checkpoint read)", f.start_step);
  group.CheckAgree("the training data (a digest of its arrays)", f.data_digest);
  group.CheckAgree("the weights before the first step", f.weights_digest);
}

}  // namespace rsd::agents
