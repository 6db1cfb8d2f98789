#include "rsd/agents/rank_agreement.h"

#include <torch/torch.h>

#include "rsd/core/checksum.h"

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

}  // namespace rsd::agents
