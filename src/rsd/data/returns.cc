#include "rsd/data/returns.h"

#include <torch/torch.h>

#include <algorithm>

#include "rsd/core/error.h"

namespace rsd::data {

std::vector<double> DiscountedReturnsToGo(const OfflineDataset& dataset, double gamma) {
  RSD_CHECK(gamma > 0.0 && gamma <= 1.0, "discount gamma must lie in (0, 1], got {}", gamma);
  std::vector<double> rtg(static_cast<size_t>(dataset.size()), 0.0);
  for (const Episode& e : dataset.Episodes()) {
    // Backwards recursion R_t = r_t + γ R_{t+1}, with R_{T_e} = 0 past the episode's last row.
    double future = 0.0;
    for (int64_t t = e.end - 1; t >= e.begin; --t) {
      future = dataset.rewards[t] + gamma * future;
      rtg[t] = future;
    }
  }
  return rtg;
}

double ReturnScale::ToUnit(double r) const {
  if (max <= min) return 0.0;
  return (r - min) / (max - min) * 2.0 - 1.0;
}

double ReturnScale::FromUnit(double u) const {
  if (max <= min) return min;
  return (u + 1.0) * 0.5 * (max - min) + min;
}

at::Tensor ReturnScale::ToUnit(const at::Tensor& r) const {
  if (max <= min) return r * 0.0;
  return (r - min) / (max - min) * 2.0 - 1.0;
}

at::Tensor ReturnScale::FromUnit(const at::Tensor& u) const {
  if (max <= min) return u * 0.0 + min;
  return (u + 1.0) * 0.5 * (max - min) + min;
}

ReturnScale ReturnScale::Fit(const std::vector<double>& returns) {
  RSD_CHECK(!returns.empty(), "cannot fit a return scale to no returns");
  const auto [lo, hi] = std::minmax_element(returns.begin(), returns.end());
  return ReturnScale{*lo, *hi};
}

}  // namespace rsd::data
