// TransitionSampler: (s, a, r, s', d) batches for the offline actor-critic baselines (CQL, CODAC, …).
//
// Built once from an OfflineDataset. A transition pairs row t with its true successor state: the
// stored next_observations when the dataset has them, else row t+1 of the same episode. Without
// next_observations an episode's last row is kept only when it is a true terminal (its target
// ignores s'); the last row of a cut episode has no known successor and is left out, so no pair
// ever crosses an episode boundary (D4RL's qlearning_dataset does the same). d = terminals only:
// a timeout ends an episode but the value after it still counts (BASELINES.md §1). Actions are
// mapped from [low, high] to [−1, 1] (every baseline works on unit actions, §1).
//
//   rsd::agents::offline::TransitionSampler sampler(dataset, -0.1, 0.1);
//   rsd::core::Rng rng(seed);
//   rsd::agents::offline::TransitionBatch b = sampler.Sample(256, rng);   // b.obs [256, obs_dim]
#pragma once

#include <ATen/core/Tensor.h>

#include <cstdint>
#include <vector>

#include "rsd/core/rng.h"
#include "rsd/core/row_slice.h"
#include "rsd/data/offline_dataset.h"

namespace rsd::agents::offline {

struct TransitionBatch {
  at::Tensor obs;       // [B, obs_dim] float32, raw units
  at::Tensor actions;   // [B, act_dim] float32 in [−1, 1]
  at::Tensor rewards;   // [B, 1]
  at::Tensor next_obs;  // [B, obs_dim]
  at::Tensor not_done;  // [B, 1]: 1 − terminal
  // Where these rows sit in a global batch (data-parallel training; empty: the batch is whole).
  // Agents draw their per-row random numbers for the whole batch (nn/row_draws.h).
  core::RowSlice rows;

  // Rows [first, first + count) of this batch, as a slice of it.
  TransitionBatch Rows(int64_t first, int64_t count) const;
};

class TransitionSampler {
 public:
  TransitionSampler(const data::OfflineDataset& dataset, double act_low, double act_high);

  // B transitions drawn uniformly with replacement.
  TransitionBatch Sample(int64_t batch, core::Rng& rng) const;
  // The transitions at the given indices (0 ≤ i < size()), in order.
  TransitionBatch Gather(const std::vector<int64_t>& indices) const;

  int64_t size() const { return static_cast<int64_t>(rewards_.size()); }
  int obs_dim() const { return obs_dim_; }
  int act_dim() const { return act_dim_; }

 private:
  int obs_dim_, act_dim_;
  std::vector<float> obs_, actions_, rewards_, next_obs_, not_done_;
};

}  // namespace rsd::agents::offline
