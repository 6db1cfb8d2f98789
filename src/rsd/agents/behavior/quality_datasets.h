// D4RL-style dataset qualities with our own SAC (BENCHMARKS.md "Risk-sensitive locomotion"):
//   expert = the best policy of a SAC run within the preset's budget,
//   medium = the snapshot whose return is closest to a third of expert's,
//   mixed  = the replay buffer up to the medium snapshot (D4RL's "medium-replay").
// medium and expert datasets are rollouts of the chosen policy (actions sampled from π, as D4RL),
// with the environment's penalties applied as the data is collected.
//
// Training the behaviour policies is the expensive step, so their actors are files: one
// <dir>/<env>/<quality>.pt (LibTorch archive) with <quality>.json (provenance: return, step, the
// command). rsd ships them under behavior/ (installed to share/rsd/behavior) and `rsd collect`
// rolls them out without retraining.
//
//   auto policy = rsd::agents::LoadBehaviorPolicy(rsd::agents::FindShippedBehavior("risky-hopper", "medium"));
//   rsd::data::OfflineDataset d = rsd::agents::RollOutPolicy("risky-hopper", config, *policy.sac, 100000, seed);
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "rsd/agents/behavior/collector.h"
#include "rsd/agents/behavior/sac.h"

namespace rsd::agents {

enum class DataQuality { kMedium, kExpert, kMixed };
DataQuality ParseQuality(const std::string& name);  // "medium" | "expert" | "mixed"
std::string QualityName(DataQuality quality);

struct SnapshotChoice {
  int expert = -1, medium = -1;  // indices into the snapshots
};
// Expert: the highest evaluation return. Medium: among snapshots before expert, the one whose
// return is closest to `medium_fraction` × expert's.
SnapshotChoice ChooseSnapshots(const std::vector<PolicySnapshot>& snapshots, double medium_fraction);

struct BehaviorPolicy {
  std::unique_ptr<Sac> sac;
  std::string env;
  std::string quality;
  int64_t hidden = 0;
  double eval_return = 0;
  int64_t train_step = 0;  // the SAC step the snapshot was taken at
  std::string source;      // where it was loaded from
};

void SaveBehaviorPolicy(const std::filesystem::path& dir, const std::string& env, const std::string& quality,
                        const PolicySnapshot& snapshot, const envs::EnvSpec& spec, int64_t hidden,
                        const std::string& command);
BehaviorPolicy LoadBehaviorPolicy(const std::filesystem::path& pt_file);
// The shipped policy file for (env, quality): looked up in $RSD_DATA_DIR/behavior if that is set
// (and only there), else next to the installed binary (../share/rsd/behavior) and in the source
// tree; an error naming the places searched and `--train-behavior` when none has it.
std::filesystem::path FindShippedBehavior(const std::string& env, const std::string& quality);

// `transitions` steps of `policy` (stochastic actions) in fresh episodes; the final, cut episode
// ends in a timeout. Rows, infos/risky and infos/penalized as in CollectReplayBuffer.
data::OfflineDataset RollOutPolicy(const std::string& env_name, core::Config& env_config, Sac& policy,
                                   int64_t transitions, uint64_t seed, std::vector<double>* episode_returns);

// The first `rows` rows of a dataset (the replay buffer up to a step), the last row a timeout
// unless it is terminal.
data::OfflineDataset FirstRows(const data::OfflineDataset& dataset, int64_t rows);

}  // namespace rsd::agents
