#include "rsd/data/penalty_resampling.h"

#include <cmath>

#include "rsd/core/error.h"

namespace rsd::data {
namespace {

const std::vector<float>& Column(const OfflineDataset& d, const char* name) {
  const auto it = d.infos.find(name);
  RSD_CHECK(it != d.infos.end(),
            "redrawing penalties needs the dataset column infos/{}, which this dataset lacks; "
            "re-create it with `rsd collect` or `rsd data import … --relabel` (they write it), or "
            "train with --set train.resample_penalties=false",
            name);
  RSD_CHECK(static_cast<int64_t>(it->second.size()) == d.size(), "infos/{} has {} rows, the dataset {}", name,
            it->second.size(), d.size());
  return it->second;
}

}  // namespace

PenaltyResampler PenaltyResampler::Fit(const OfflineDataset& dataset, double gamma, double probability) {
  RSD_CHECK(gamma > 0.0 && gamma <= 1.0, "discount gamma must lie in (0, 1], got {}", gamma);
  const std::vector<float>& risky = Column(dataset, "risky");
  const std::vector<float>& penalized = Column(dataset, "penalized");
  const std::vector<float>& shift = Column(dataset, "penalty_shift");

  PenaltyResampler r;
  r.gamma_ = gamma;
  const int64_t n = dataset.size();
  r.shift_.assign(n, 0.0F);
  r.base_return_.assign(n, 0.0);
  r.next_risky_.assign(n, -1);
  r.after_risky_.assign(n, -1);
  for (int64_t t = 0; t < n; ++t) {
    RSD_CHECK(penalized[t] == 0.0F || risky[t] != 0.0F,
              "row {} is penalized but not risky; infos/risky and infos/penalized disagree", t);
    if (risky[t] != 0.0F) {
      ++r.risky_rows_;
      r.shift_[t] = shift[t];
    }
    if (penalized[t] != 0.0F) ++r.penalized_rows_;
  }
  if (std::isnan(probability)) {
    RSD_CHECK(r.risky_rows_ > 0,
              "the dataset has no risky rows, so the penalty rate cannot be estimated; set "
              "train.penalty_probability or train with --set train.resample_penalties=false");
    probability = static_cast<double>(r.penalized_rows_) / static_cast<double>(r.risky_rows_);
  }
  RSD_CHECK(probability >= 0.0 && probability <= 1.0, "penalty probability must lie in [0, 1], got {}",
            probability);
  r.probability_ = probability;

  for (const Episode& e : dataset.Episodes()) {
    // Backwards over the episode: B_t = (r_t − fired penalty) + γ B_{t+1}, and the next risky row.
    double future = 0.0;
    int64_t next = -1;
    for (int64_t t = e.end - 1; t >= e.begin; --t) {
      const double base_reward = dataset.rewards[t] - (penalized[t] != 0.0F ? shift[t] : 0.0F);
      future = base_reward + gamma * future;
      r.base_return_[t] = future;
      r.after_risky_[t] = next;
      if (risky[t] != 0.0F) next = t;
      r.next_risky_[t] = next;
    }
  }
  return r;
}

double PenaltyResampler::Walk(int64_t row, core::Rng* rng) const {
  double value = base_return_[row];
  for (int64_t u = next_risky_[row]; u >= 0; u = after_risky_[u]) {
    if (rng == nullptr || rng->Bernoulli(probability_)) {
      value += std::pow(gamma_, static_cast<double>(u - row)) * shift_[u];
    }
  }
  return value;
}

}  // namespace rsd::data
