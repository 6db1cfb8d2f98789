// CollectReplayBuffer: CODAC's data recipe (BENCHMARKS.md) — train a risk-neutral SAC online on the
// risky environment and keep its whole replay buffer: `random_steps` uniformly random actions
// first, then one gradient update per environment step. Sampled penalties are baked into the
// rewards; infos/risky and infos/penalized record them, metadata/ records the provenance.
//
//   rsd::agents::CollectOptions options;              // 1,000 random + 10,000 learning steps
//   rsd::data::OfflineDataset d = rsd::agents::CollectReplayBuffer("risky-pointmass", config, options);
#pragma once

#include <string>
#include <vector>

#include "rsd/agents/behavior/sac.h"
#include "rsd/core/config.h"
#include "rsd/data/offline_dataset.h"

namespace rsd::agents {

struct CollectOptions {
  int64_t random_steps = 1000;
  int64_t total_steps = 11000;  // CODAC: 1,000 random steps + 100 epochs × 100 steps
  uint64_t seed = 0;
  int threads = 1;
  SacOptions sac;
};

CollectOptions ReadCollectOptions(core::Config& config);

struct CollectStats {
  std::vector<double> episode_returns;  // every episode of the run, in order
  double seconds = 0;
};

data::OfflineDataset CollectReplayBuffer(const std::string& env_name, core::Config& env_config,
                                         const CollectOptions& options, CollectStats* stats = nullptr);

}  // namespace rsd::agents
