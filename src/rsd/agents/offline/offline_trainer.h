// TrainOffline: the fixed-budget training loop every offline baseline shares — sample a batch,
// Update, log, checkpoint, resume — with the same progress line, train_log.csv and atomic
// checkpoints as RS-Diffuser's trainer, and bit-exact --resume.
//
// A seed's directory holds train_log.csv (step, the agent's losses, steps_per_s) and
// checkpoints/<step>/ with agent.json (algorithm and task), agent.pt (every module), and
// train_state.pt / train_state.json (optimizers, the agent's generator, the sampler's stream and the
// partial log window); checkpoints/latest names the newest. LoadOfflineAgent rebuilds the agent
// from a checkpoint and the run's config.
//
//   OfflineTrainSummary s = TrainOffline(dataset, "cql", config, options, "runs/cql/seed_0", false);
//   std::unique_ptr<OfflineAgent> agent = LoadOfflineAgent(LatestCheckpoint(dir), config);
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "rsd/agents/offline/offline_agent.h"
#include "rsd/core/config.h"
#include "rsd/data/offline_dataset.h"
#include "rsd/distributed/process_group.h"

namespace rsd::agents::offline {

struct OfflineTrainOptions {
  int64_t steps = 10000;  // gradient steps (CODAC's PointMass budget: 100 epochs × 100)
  int64_t batch = 256;
  int64_t log_every = 100;
  int64_t checkpoint_every = 1000;
  uint64_t seed = 0;
  int threads = 0;  // intra-op threads; 0: every core this process may use (nn::ResolveThreads)
  // The precision of the networks' products (nn/packed_linear.h): "fp32", or "bf16" for BF16
  // operands with FP32 sums (AMX-BF16 tiles, else AVX512-BF16), refused on a CPU with neither (a
  // CPU-speed variant).
  std::string products = "fp32";
};

// The task of a dataset: its dimensions and recorded action bounds (metadata act_low / act_high).
AgentSpec DatasetAgentSpec(const data::OfflineDataset& dataset);

// Reads train.steps, train.batch, train.log_every, train.checkpoint_every, train.seed, train.threads,
// train.products.
OfflineTrainOptions ReadOfflineTrainOptions(core::Config& config);

struct OfflineTrainSummary {
  int64_t first_step = 0, last_step = 0;
  double seconds = 0;
  double comm_seconds = 0;  // data-parallel: wall seconds in collectives (all-reduce and waiting)
  LossLog last_losses;  // the last log row's averages
};

// Trains `algo` (see baselines/registry.h) on the dataset; the agent reads its options from
// `config`. resume continues from run_dir/checkpoints/latest.
//
// With a process group (data-parallel training, docs/DISTRIBUTED.md) every rank draws the whole
// batch of train.batch transitions from the shared seeded stream and updates on its own
// train.batch / W rows (data_parallel.h: the agents draw their noise for all rows and average each
// optimizer step's gradients), so W processes take the one-process steps up to float rounding;
// rank 0 writes the log and the checkpoints, and resume needs no per-rank state.
OfflineTrainSummary TrainOffline(const data::OfflineDataset& dataset, const std::string& algo, core::Config& config,
                                 const OfflineTrainOptions& options, const std::filesystem::path& run_dir, bool resume,
                                 distributed::ProcessGroup* group = nullptr);

// The agent a checkpoint directory holds (its agent.json names the algorithm and task).
std::unique_ptr<OfflineAgent> LoadOfflineAgent(const std::filesystem::path& checkpoint, core::Config& config);

}  // namespace rsd::agents::offline
