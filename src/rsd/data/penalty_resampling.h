// PenaltyResampler: fresh Monte Carlo returns with every risky step's penalty redrawn.
//
// The critic learns a return distribution by quantile regression on Monte Carlo returns (paper
// eq. 6–8), so its lower tail can only be as good as the tail the data shows. A penalty that fires
// with probability p on a risky step appears in the data about p·(risky rows) times: the Risky
// PointMass buffer holds ≈ 300 risky rows and ≈ 20 fired penalties, too few for a critic over noisy
// windows to see that crossing the disk costs CVaR_0.1 ≈ −70 (docs/results/pointmass_cpu.md).
//
// In every benchmark here the penalty is an independent Bernoulli draw on a risky step that changes
// the reward only, never the next state. Given the stored path, a return is then
//
//   R_t = B_t + Σ_{u ≥ t, u risky, same episode} γ^{u−t} · Z_u · shift_u,   Z_u ~ Bernoulli(p),
//
// with B_t the discounted return-to-go with every fired penalty removed and shift_u the reward
// change the penalty makes at row u (dataset column infos/penalty_shift, written by `rsd collect`
// and `rsd data import --relabel`). SampleReturn draws R_t afresh, so each time a window is sampled
// the critic sees a new draw from the return's exact conditional law instead of the data's one
// draw. p is the dataset's own rate (fired / risky rows) unless the user gives it.
//
//   auto resampler = rsd::data::PenaltyResampler::Fit(dataset, /*gamma=*/0.99, /*probability=*/NAN);
//   double r = resampler.SampleReturn(row, rng);
#pragma once

#include <cstdint>
#include <vector>

#include "rsd/core/rng.h"
#include "rsd/data/offline_dataset.h"

namespace rsd::data {

class PenaltyResampler {
 public:
  // Needs infos/risky, infos/penalized and infos/penalty_shift; an error names what is missing and
  // how to get it. `probability` NaN: estimate it as fired / risky rows (an error if none is risky).
  static PenaltyResampler Fit(const OfflineDataset& dataset, double gamma, double probability);

  // One draw of R_t (raw reward units) for the window starting at `row`.
  double SampleReturn(int64_t row, core::Rng& rng) const { return Walk(row, &rng); }
  // The return with no penalty drawn (B_t) and with every risky row's penalty fired.
  double BaseReturn(int64_t row) const { return base_return_[row]; }
  double WorstReturn(int64_t row) const { return Walk(row, nullptr); }

  double probability() const { return probability_; }
  int64_t risky_rows() const { return risky_rows_; }
  int64_t penalized_rows() const { return penalized_rows_; }

 private:
  // B_t plus the discounted shifts of the risky rows whose penalty fires: each with probability p
  // drawn from `rng`, or all of them when `rng` is null.
  double Walk(int64_t row, core::Rng* rng) const;

  double gamma_ = 1.0;
  double probability_ = 0.0;
  int64_t risky_rows_ = 0;
  int64_t penalized_rows_ = 0;
  std::vector<double> base_return_;  // [S] B_t
  std::vector<float> shift_;         // [S] shift_u (0 on safe rows)
  std::vector<int64_t> next_risky_;  // [S] first risky row ≥ t in t's episode, −1 if none
  std::vector<int64_t> after_risky_;  // [S] first risky row > t in t's episode, −1 if none
};

}  // namespace rsd::data
