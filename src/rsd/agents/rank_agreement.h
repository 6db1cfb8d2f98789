// What the ranks of a data-parallel job must share, checked before the first step (every rank must
// train the same model on the same data from the same state; ProcessGroup::CheckAgree), and the
// weights' digest they compare again at every checkpoint, which catches ranks drifting apart.
// Both trainers (RS-Diffuser's and the baselines') use them.
//
//   const int64_t rows = RowsPerRank(batch, group);          // B / W, or an error
//   CheckRanksAgree(*group, {seed, steps, batch, step, DatasetDigest(d), WeightsDigest({&actor, &critic})});
#pragma once

#include <torch/nn/module.h>

#include <cstdint>
#include <vector>

#include "rsd/data/offline_dataset.h"
#include "rsd/distributed/process_group.h"

namespace rsd::agents {

// FNV-1a over observations, actions, rewards and terminals; non-negative (CheckAgree compares int64).
int64_t DatasetDigest(const data::OfflineDataset& dataset);
// FNV-1a over every parameter of the modules, in order; non-negative.
int64_t WeightsDigest(const std::vector<const torch::nn::Module*>& modules);

// This rank's share of a global batch (the whole batch without a group); an error unless the batch
// splits evenly.
int64_t RowsPerRank(int64_t batch, const distributed::ProcessGroup* group);

struct JobFacts {
  int64_t seed = 0, steps = 0, batch = 0;
  int64_t start_step = 0;  // the step training starts from (the checkpoint read)
  int64_t data_digest = 0, weights_digest = 0;
};
// Fails on every rank, naming what differs, unless all ranks pass the same facts.
void CheckRanksAgree(distributed::ProcessGroup& group, const JobFacts& facts);

}  // namespace rsd::agents
