// WindowSampler: random plan windows (s_t, [s_t … s_{t+H}], R_t) for training planner and critic.
//
// A window never mixes two episodes: where t + h passes the episode's last row, the frame repeats
// that last state (the agent "stays" where the data stops), which is how a plan near an episode's
// end is padded. States are normalized with the given Normalizer; returns stay in raw units.
//
//   rsd::data::WindowSampler sampler(dataset, /*horizon=*/32, rtg, normalizer, seed);
//   rsd::data::PlanBatch b = sampler.Sample(256);   // b.plan [256, 33, obs_dim]
#pragma once

#include <ATen/core/Tensor.h>

#include <cstdint>
#include <optional>
#include <vector>

#include "rsd/core/rng.h"
#include "rsd/core/row_slice.h"
#include "rsd/data/normalizer.h"
#include "rsd/data/offline_dataset.h"
#include "rsd/data/penalty_resampling.h"

namespace rsd::data {

struct PlanBatch {
  at::Tensor state;     // [B, obs_dim] float32, normalized s_t (= plan[:, 0])
  at::Tensor plan;      // [B, H+1, obs_dim] float32, normalized s_t … s_{t+H}
  at::Tensor returns;   // [B] float32, raw Monte Carlo return-to-go R_t (eq. 6)
  at::Tensor action;    // [B, act_dim] float32, a_t
  at::Tensor next_state;  // [B, obs_dim] float32, normalized s_{t+1} (real one where has_next)
  at::Tensor has_next;  // [B] float32, 1 where s_{t+1} is a real next state for inverse dynamics
  at::Tensor frame_flags;  // [B, H+1] float32 0/1 per frame (SetFrameFlags), else undefined
  std::vector<int64_t> rows;  // the dataset rows t
  core::RowSlice slice;       // where these rows sit in a global batch (data-parallel training)

  // Rows [first, first + count) of this batch, with `slice` saying where they came from.
  PlanBatch Rows(int64_t first, int64_t count) const;
};

class WindowSampler {
 public:
  WindowSampler(const OfflineDataset& dataset, int horizon, std::vector<double> returns_to_go,
                const Normalizer& normalizer, uint64_t seed);

  // From now on Sample() gives each window a fresh draw of R_t with its risky-step penalties
  // redrawn (PenaltyResampler) instead of the stored return-to-go; the draws use rng().
  void ResamplePenalties(PenaltyResampler resampler) { resampler_ = std::move(resampler); }

  // Per-row 0/1 flags (e.g. infos/risky, [S]) that batches carry per frame as frame_flags; frames
  // past an episode's end repeat its last row's flag, as they repeat its state.
  void SetFrameFlags(std::vector<float> flags);

  // Marks the windows that hold at least one flagged row (flags [S], e.g. infos/risky) among the
  // frames they show, so SampleEmphasized can draw them with probability `fraction`.
  void EmphasizeFlaggedWindows(const std::vector<float>& flags, double fraction);
  // Rows of the windows EmphasizeFlaggedWindows marked (ascending).
  const std::vector<int64_t>& flagged_windows() const { return flagged_windows_; }

  // Uniformly random rows t (every row starts a valid window).
  PlanBatch Sample(int batch_size);
  // Like Sample, but each window is, with probability `fraction`, one of the flagged windows
  // (uniformly among them) instead of a uniformly random row. Selection depends only on the
  // window's own rows, so the return law given a clean window is unchanged; what changes is how
  // often the critic sees the rare windows (the trainer's train.critic_risky_fraction).
  PlanBatch SampleEmphasized(int batch_size);
  // The windows that start at the given rows, with the stored returns-to-go.
  PlanBatch Gather(const std::vector<int64_t>& rows) const;

  int horizon() const { return horizon_; }
  int64_t size() const { return static_cast<int64_t>(episode_end_.size()); }
  // One past the last row of the episode that holds `row`.
  int64_t EpisodeEnd(int64_t row) const { return episode_end_[row]; }
  core::Rng& rng() { return rng_; }

 private:
  int horizon_;
  int obs_dim_;
  int act_dim_;
  std::vector<float> normalized_obs_;   // [S * obs_dim]
  std::vector<float> normalized_next_;  // [S * obs_dim]: s_{t+1}, from next_observations if given
  std::vector<uint8_t> has_next_;       // [S]
  std::vector<float> actions_;          // [S * act_dim]
  std::vector<double> returns_to_go_;   // [S]
  std::vector<int64_t> episode_end_;    // [S]
  std::optional<PenaltyResampler> resampler_;
  std::vector<float> frame_flags_;  // [S] or empty
  std::vector<int64_t> flagged_windows_;
  double flagged_fraction_ = 0.0;
  core::Rng rng_;

  PlanBatch SampleRows(std::vector<int64_t> rows);
};

}  // namespace rsd::data
