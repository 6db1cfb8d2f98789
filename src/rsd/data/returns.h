// Monte Carlo discounted return-to-go (paper eq. 6): the critic's regression target.
//
// R_t = Σ_{ℓ=0}^{T_e−t−1} γ^ℓ r_{t+ℓ}, restarted at every episode boundary. At a terminal the sum
// simply stops (no future reward exists). At a time-limit truncation, or where the dataset ends,
// the future is unknown; rsd cuts the sum at the last stored reward, exactly as eq. 6 reads with
// T_e the last stored index, and does not bootstrap. Near such a cut the target misses the
// discounted value of what would have followed, γ^{T_e−t}·V(s_{T_e}): it is biased low where that
// value is positive (locomotion) and biased high where it is negative (PointMass and Ant, whose
// per-step rewards are negative distances). For γ = 0.99 and 100+ step episodes this matters only
// for the last steps before the cut.
//
//   std::vector<double> rtg = rsd::data::DiscountedReturnsToGo(dataset, 0.99);  // [S]
#pragma once

#include <ATen/core/Tensor.h>

#include <vector>

#include "rsd/data/offline_dataset.h"

namespace rsd::data {

std::vector<double> DiscountedReturnsToGo(const OfflineDataset& dataset, double gamma);

// Min and max of a set of returns, and the affine map to [−1, 1] the critic is trained in.
struct ReturnScale {
  double min = -1.0;
  double max = 1.0;
  // (R − min) / (max − min) · 2 − 1; a degenerate range (max == min) maps everything to 0.
  double ToUnit(double r) const;
  double FromUnit(double u) const;
  // Elementwise tensor forms of the same maps (critic targets, predicted quantiles).
  at::Tensor ToUnit(const at::Tensor& r) const;
  at::Tensor FromUnit(const at::Tensor& u) const;
  static ReturnScale Fit(const std::vector<double>& returns);
};

}  // namespace rsd::data
