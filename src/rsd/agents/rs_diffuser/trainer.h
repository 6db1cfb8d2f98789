// Training RS-Diffuser (paper Algorithm 1): every step samples plan windows and updates the
// planner, the critic and the inverse dynamics, each with its own Adam; the EMA planner follows.
// Checkpoints (model, optimizers, random-number states, step) are written atomically every
// `checkpoint_every` steps and at the end, and `resume` continues from checkpoints/latest to the
// same weights an uninterrupted run with the same seed and thread count reaches.
//
//   rsd::agents::TrainRsDiffuser(dataset, options, "runs/pm", /*resume=*/false);
//
// Run directory: checkpoints/<step>/ (model.pt, model.json, train_state.pt, train_state.json),
// checkpoints/latest (the name of the newest), train_log.csv (one more column, ranking_critic_loss, when
// the model has a ranking critic).
#pragma once

#include <filesystem>

#include "rsd/agents/checkpoint_layout.h"
#include "rsd/agents/rs_diffuser/options.h"
#include "rsd/data/offline_dataset.h"
#include "rsd/distributed/process_group.h"

namespace rsd::agents {

struct TrainSummary {
  int64_t first_step = 0;  // 0 for a fresh run, the checkpoint's step when resumed
  int64_t last_step = 0;
  double seconds = 0;
  double planner_loss = 0, critic_loss = 0, invdyn_loss = 0;  // means over the last log window
  double ranking_critic_loss = 0;  // the same, for model.ranking_critic (0 when off)
  double comm_seconds = 0;  // data-parallel: seconds inside collectives (all-reduce and waiting)
};

// With a process group (rsd train --nproc / --world-size), this process is one rank of a
// data-parallel job: every rank draws the same global batch of train.batch windows and the same
// noise, computes the losses of its own train.batch / W rows, and the gradients are averaged
// (distributed/gradient_averager.h) before every rank takes the same optimizer step — the step one
// process takes with the whole batch, up to float rounding. Rank 0 alone writes the log and the
// checkpoints; on resume every rank reads the same checkpoint (one machine, or a shared file system).
TrainSummary TrainRsDiffuser(const data::OfflineDataset& dataset, const RsDiffuserOptions& options,
                             const std::filesystem::path& run_dir, bool resume,
                             distributed::ProcessGroup* group = nullptr);

// Checks, before anything is written, that `dataset` (read from `source`) can train with `options`:
// the columns the options read (infos/risky, …), at least one episode as long as a plan window, and,
// when resuming, the observation and action widths of the checkpoint in `run_dir`. Every failure is
// an rsd::Error naming the file, the key and what to change. TrainRsDiffuser calls it too.
void CheckTrainingData(const data::OfflineDataset& dataset, const std::string& source,
                       const RsDiffuserOptions& options, const std::filesystem::path& run_dir, bool resume);

// Rewrites a train_log.csv with `header` and only its rows up to `step` (a resumed run rewrites
// what came after its checkpoint); a missing file becomes the header alone. Shared by every trainer.
void TruncateLog(const std::filesystem::path& path, int64_t step, const std::string& header);

}  // namespace rsd::agents
