#include "rsd/data/window_sampler.h"

#include <torch/torch.h>

#include <algorithm>
#include <cstring>

#include "rsd/core/error.h"

namespace rsd::data {

WindowSampler::WindowSampler(const OfflineDataset& dataset, int horizon,
                             std::vector<double> returns_to_go, const Normalizer& normalizer,
                             uint64_t seed)
    : horizon_(horizon),
      obs_dim_(dataset.obs_dim),
      act_dim_(dataset.act_dim),
      normalized_obs_(dataset.observations),
      actions_(dataset.actions),
      returns_to_go_(std::move(returns_to_go)),
      rng_(seed) {
  RSD_CHECK(horizon >= 1, "plan horizon must be at least 1, got {}", horizon);
  RSD_CHECK(static_cast<int64_t>(returns_to_go_.size()) == dataset.size(),
            "returns-to-go have {} rows, the dataset {}", returns_to_go_.size(), dataset.size());
  RSD_CHECK(normalizer.dim() == obs_dim_, "normalizer width {} does not match observations ({})",
            normalizer.dim(), obs_dim_);
  normalizer.NormalizeInPlace(normalized_obs_);
  const int64_t n = dataset.size();
  episode_end_.resize(n);
  has_next_.assign(n, 0);
  normalized_next_.assign(n * obs_dim_, 0.0F);
  for (const Episode& e : dataset.Episodes()) {
    for (int64_t t = e.begin; t < e.end; ++t) {
      episode_end_[t] = e.end;
      // s_{t+1}: the next row within the episode, else (last transition) next_observations if stored.
      const float* next = nullptr;
      if (t + 1 < e.end) {
        next = dataset.Observation(t + 1);
      } else if (dataset.has_next_observations()) {
        next = dataset.NextObservation(t);
      }
      if (next != nullptr) {
        std::memcpy(normalized_next_.data() + t * obs_dim_, next, obs_dim_ * sizeof(float));
        has_next_[t] = 1;
      }
    }
  }
  normalizer.NormalizeInPlace(normalized_next_);
}

void WindowSampler::SetFrameFlags(std::vector<float> flags) {
  RSD_CHECK(static_cast<int64_t>(flags.size()) == size(), "frame flags have {} rows, the dataset {}",
            flags.size(), size());
  for (float& f : flags) f = f != 0.0F ? 1.0F : 0.0F;
  frame_flags_ = std::move(flags);
}

void WindowSampler::EmphasizeFlaggedWindows(const std::vector<float>& flags, double fraction) {
  RSD_CHECK(static_cast<int64_t>(flags.size()) == size(), "window flags have {} rows, the dataset {}",
            flags.size(), size());
  RSD_CHECK(fraction >= 0.0 && fraction <= 1.0,
            "the fraction of flagged windows per batch must lie in [0, 1], got {}", fraction);
  flagged_windows_.clear();
  // A window at t shows rows t … min(t + H, episode end − 1); scanning backwards, `next_flag` is
  // the first flagged row at or after t within the episode.
  int64_t next_flag = -1;
  for (int64_t t = size() - 1; t >= 0; --t) {
    if (t + 1 == episode_end_[t]) next_flag = -1;  // last row of an episode
    if (flags[t] != 0.0F) next_flag = t;
    if (next_flag >= 0 && next_flag <= t + horizon_) flagged_windows_.push_back(t);
  }
  std::reverse(flagged_windows_.begin(), flagged_windows_.end());
  RSD_CHECK(fraction == 0.0 || !flagged_windows_.empty(),
            "no window of the dataset holds a flagged (risky) row, so none can be emphasized; set "
            "train.critic_risky_fraction = 0");
  flagged_fraction_ = fraction;
}

PlanBatch PlanBatch::Rows(int64_t first, int64_t count) const {
  const int64_t b = plan.size(0);
  RSD_CHECK(first >= 0 && count >= 1 && first + count <= b, "rows [{}, {}) lie outside a batch of {}", first,
            first + count, b);
  const auto part = [&](const at::Tensor& t) { return t.defined() ? t.narrow(0, first, count) : t; };
  PlanBatch out;
  out.state = part(state);
  out.plan = part(plan);
  out.returns = part(returns);
  out.action = part(action);
  out.next_state = part(next_state);
  out.has_next = part(has_next);
  out.frame_flags = part(frame_flags);
  out.rows.assign(rows.begin() + first, rows.begin() + first + count);
  out.slice = {slice.First() + first, slice.Rows(b)};
  return out;
}

PlanBatch WindowSampler::Sample(int batch_size) {
  RSD_CHECK(batch_size > 0, "batch size must be positive, got {}", batch_size);
  std::vector<int64_t> rows(batch_size);
  for (auto& r : rows) r = static_cast<int64_t>(rng_.UniformInt(static_cast<uint64_t>(size())));
  return SampleRows(std::move(rows));
}

PlanBatch WindowSampler::SampleEmphasized(int batch_size) {
  RSD_CHECK(batch_size > 0, "batch size must be positive, got {}", batch_size);
  std::vector<int64_t> rows(batch_size);
  const auto flagged = static_cast<uint64_t>(flagged_windows_.size());
  for (auto& r : rows) {
    if (flagged > 0 && rng_.Uniform() < flagged_fraction_) {
      r = flagged_windows_[rng_.UniformInt(flagged)];
    } else {
      r = static_cast<int64_t>(rng_.UniformInt(static_cast<uint64_t>(size())));
    }
  }
  return SampleRows(std::move(rows));
}

PlanBatch WindowSampler::SampleRows(std::vector<int64_t> rows) {
  PlanBatch batch = Gather(rows);
  if (resampler_) {
    float* ret = batch.returns.data_ptr<float>();
    for (size_t i = 0; i < rows.size(); ++i) ret[i] = static_cast<float>(resampler_->SampleReturn(rows[i], rng_));
  }
  return batch;
}

PlanBatch WindowSampler::Gather(const std::vector<int64_t>& rows) const {
  const auto b = static_cast<int64_t>(rows.size());
  const int64_t frames = horizon_ + 1;
  PlanBatch batch;
  batch.plan = torch::empty({b, frames, obs_dim_}, torch::kFloat32);
  batch.returns = torch::empty({b}, torch::kFloat32);
  batch.action = torch::empty({b, act_dim_}, torch::kFloat32);
  batch.next_state = torch::empty({b, obs_dim_}, torch::kFloat32);
  batch.has_next = torch::empty({b}, torch::kFloat32);
  float* plan = batch.plan.data_ptr<float>();
  float* ret = batch.returns.data_ptr<float>();
  float* act = batch.action.data_ptr<float>();
  float* next = batch.next_state.data_ptr<float>();
  float* has_next = batch.has_next.data_ptr<float>();
  float* flags = nullptr;
  if (!frame_flags_.empty()) {
    batch.frame_flags = torch::empty({b, frames}, torch::kFloat32);
    flags = batch.frame_flags.data_ptr<float>();
  }
  const size_t row_bytes = obs_dim_ * sizeof(float);
  for (int64_t i = 0; i < b; ++i) {
    const int64_t t = rows[i];
    RSD_CHECK(t >= 0 && t < size(), "window row {} is outside the dataset (0..{})", t, size() - 1);
    const int64_t last = episode_end_[t] - 1;
    for (int64_t h = 0; h < frames; ++h) {
      // Past the episode's end the last state repeats: a window never enters the next episode.
      const int64_t source = std::min(t + h, last);
      std::memcpy(plan + (i * frames + h) * obs_dim_, normalized_obs_.data() + source * obs_dim_,
                  row_bytes);
      if (flags != nullptr) flags[i * frames + h] = frame_flags_[source];
    }
    ret[i] = static_cast<float>(returns_to_go_[t]);
    std::memcpy(act + i * act_dim_, actions_.data() + t * act_dim_, act_dim_ * sizeof(float));
    std::memcpy(next + i * obs_dim_, normalized_next_.data() + t * obs_dim_, row_bytes);
    has_next[i] = has_next_[t] != 0 ? 1.0F : 0.0F;
  }
  batch.state = batch.plan.select(1, 0).clone();
  batch.rows = rows;
  return batch;
}

}  // namespace rsd::data
