// Digests that the ranks of a data-parallel job compare (ProcessGroup::CheckAgree) before the first
// step — every rank must train the same model on the same data from the same state — and, for the
// weights, at every checkpoint, which catches ranks drifting apart.
//
//   group.CheckAgree("the training data (a digest of its arrays)", DatasetDigest(dataset));
//   group.CheckAgree("the weights before the first step", WeightsDigest({&actor, &critic}));
#pragma once

#include <torch/nn/module.h>

#include <cstdint>
#include <vector>

#include "rsd/data/offline_dataset.h"

namespace rsd::agents {

// FNV-1a over observations, actions, rewards and terminals; non-negative (CheckAgree compares int64).
int64_t DatasetDigest(const data::OfflineDataset& dataset);
// FNV-1a over every parameter of the modules, in order; non-negative.
int64_t WeightsDigest(const std::vector<const torch::nn::Module*>& modules);

}  // namespace rsd::agents
