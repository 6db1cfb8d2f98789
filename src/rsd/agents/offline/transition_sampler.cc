#include "rsd/agents/offline/transition_sampler.h"

#include <torch/torch.h>

#include <algorithm>

#include "rsd/core/error.h"

namespace rsd::agents::offline {

TransitionSampler::TransitionSampler(const data::OfflineDataset& d, double act_low, double act_high)
    : obs_dim_(d.obs_dim), act_dim_(d.act_dim) {
  RSD_CHECK(act_high > act_low, "action bounds must satisfy low < high, got [{}, {}]", act_low, act_high);
  const double half_range = 0.5 * (act_high - act_low), centre = 0.5 * (act_high + act_low);
  for (const data::Episode& e : d.Episodes()) {
    for (int64_t t = e.begin; t < e.end; ++t) {
      const float* next = nullptr;
      if (d.has_next_observations()) {
        next = d.NextObservation(t);
      } else if (t + 1 < e.end) {
        next = d.Observation(t + 1);
      } else if (d.terminals[t] != 0) {
        next = d.Observation(t);  // a true terminal: the target ignores s' (d = 1), any state will do
      } else {
        continue;  // the last row of a cut episode: its successor state is not in the data
      }
      obs_.insert(obs_.end(), d.Observation(t), d.Observation(t) + obs_dim_);
      next_obs_.insert(next_obs_.end(), next, next + obs_dim_);
      for (int j = 0; j < act_dim_; ++j) {
        actions_.push_back(static_cast<float>((d.Action(t)[j] - centre) / half_range));
      }
      rewards_.push_back(d.rewards[t]);
      not_done_.push_back(d.terminals[t] != 0 ? 0.0F : 1.0F);
    }
  }
  RSD_CHECK(!rewards_.empty(), "the dataset holds no transition with a known next state ({} rows); offline "
            "actor-critics need (s, a, r, s') pairs", d.size());
}

TransitionBatch TransitionSampler::Gather(const std::vector<int64_t>& indices) const {
  const auto b = static_cast<int64_t>(indices.size());
  TransitionBatch out;
  out.obs = torch::empty({b, obs_dim_});
  out.actions = torch::empty({b, act_dim_});
  out.rewards = torch::empty({b, 1});
  out.next_obs = torch::empty({b, obs_dim_});
  out.not_done = torch::empty({b, 1});
  float *o = out.obs.data_ptr<float>(), *a = out.actions.data_ptr<float>(), *r = out.rewards.data_ptr<float>();
  float *n = out.next_obs.data_ptr<float>(), *nd = out.not_done.data_ptr<float>();
  for (int64_t i = 0; i < b; ++i) {
    const int64_t j = indices[i];
    RSD_CHECK(j >= 0 && j < size(), "transition index {} outside [0, {})", j, size());
    std::copy_n(obs_.data() + j * obs_dim_, obs_dim_, o + i * obs_dim_);
    std::copy_n(next_obs_.data() + j * obs_dim_, obs_dim_, n + i * obs_dim_);
    std::copy_n(actions_.data() + j * act_dim_, act_dim_, a + i * act_dim_);
    r[i] = rewards_[j];
    nd[i] = not_done_[j];
  }
  return out;
}

TransitionBatch TransitionBatch::Rows(int64_t first, int64_t count) const {
  const int64_t b = obs.size(0);
  RSD_CHECK(first >= 0 && count >= 1 && first + count <= b, "rows [{}, {}) lie outside a batch of {}", first,
            first + count, b);
  TransitionBatch out;
  out.obs = obs.narrow(0, first, count);
  out.actions = actions.narrow(0, first, count);
  out.rewards = rewards.narrow(0, first, count);
  out.next_obs = next_obs.narrow(0, first, count);
  out.not_done = not_done.narrow(0, first, count);
  out.rows = {rows.First() + first, rows.Rows(b)};
  return out;
}

TransitionBatch TransitionSampler::Sample(int64_t batch, core::Rng& rng) const {
  std::vector<int64_t> indices(static_cast<size_t>(batch));
  for (int64_t& i : indices) i = static_cast<int64_t>(rng.UniformInt(static_cast<uint64_t>(size())));
  return Gather(indices);
}

}  // namespace rsd::agents::offline
