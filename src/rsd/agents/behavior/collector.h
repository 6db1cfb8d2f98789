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
#include "rsd/agents/behavior/scripted_paths.h"
#include "rsd/core/config.h"
#include "rsd/data/offline_dataset.h"
#include "rsd/envs/env.h"

namespace rsd::agents {

struct CollectOptions {
  int64_t random_steps = 1000;
  int64_t total_steps = 11000;  // CODAC: 1,000 random steps + 100 epochs × 100 steps
  uint64_t seed = 0;
  int threads = 1;
  // Every eval_every steps (0: never) the deterministic policy plays eval_episodes episodes and a
  // snapshot of its actor is kept: the medium and expert behaviour policies are chosen from these.
  int64_t eval_every = 0;
  int eval_episodes = 5;
  // Potential-based shaping of the rewards the behaviour SAC learns from (Ng, Harada & Russell
  // 1999), with potential φ(s) = −k·‖goal − xy‖ and φ = 0 once the episode has terminated:
  //   r_sac = r + γ·φ(s′) − φ(s)
  // It leaves the optimal policy unchanged and rewards progress toward the goal at once, which the
  // −distance reward of Risky Ant only does through long discounted sums. Only the SAC's own
  // buffer sees it: the dataset rows hold the environment's reward. 0 (default): no shaping, the
  // CODAC recipe. Needs a task with a goal (Env::Goal).
  double progress_shaping = 0;
  SacOptions sac;
  // Scripted straight and detour episodes appended after the buffer ([scripted]; risky-pointmass
  // only): `rsd collect` adds them, CollectReplayBuffer does not.
  ScriptedPathOptions scripted;
};

CollectOptions ReadCollectOptions(core::Config& config);

struct PolicySnapshot {
  int64_t step = 0;          // environment steps taken when the snapshot was made
  double eval_return = 0;    // mean return of its deterministic evaluation episodes
  std::string actor;         // Sac::SaveActor() archive
};

struct CollectStats {
  std::vector<double> episode_returns;  // every episode of the run, in order
  std::vector<PolicySnapshot> snapshots;
  double seconds = 0;
};

// Appends one dataset row: what was observed, done and received; `cut` (the budget ends here)
// marks a still-running episode as a timeout.
void AppendTransition(data::OfflineDataset& dataset, const std::vector<double>& obs,
                      const std::vector<double>& action, const envs::StepResult& result, bool cut);

// Mean return of `episodes` deterministic episodes of `sac` (seeds derived from `seed`); with
// `goals_reached`, also how many of them ended at the goal.
double EvaluatePolicy(Sac& sac, envs::Env& env, int episodes, uint64_t seed, int* goals_reached = nullptr);

data::OfflineDataset CollectReplayBuffer(const std::string& env_name, core::Config& env_config,
                                         const CollectOptions& options, CollectStats* stats = nullptr);

}  // namespace rsd::agents
