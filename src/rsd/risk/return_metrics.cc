#include "rsd/risk/return_metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "rsd/core/error.h"

namespace rsd::risk {
namespace {

std::vector<double> SortedCopy(const std::vector<double>& values, const char* what) {
  RSD_CHECK(!values.empty(), "{} of an empty set of returns is undefined; run at least one episode",
            what);
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  return sorted;
}

int TailCount(size_t n, double alpha) {
  RSD_CHECK(alpha > 0.0 && alpha <= 1.0, "alpha must lie in (0, 1], got {}", alpha);
  // The small slack keeps 0.1 * 100 = 10 even where it rounds to 9.999….
  const int k = static_cast<int>(std::floor(alpha * static_cast<double>(n) + 1e-9));
  return std::max(1, k);
}

}  // namespace

double EmpiricalCvar(const std::vector<double>& values, double alpha) {
  const std::vector<double> sorted = SortedCopy(values, "CVaR");
  const int k = TailCount(sorted.size(), alpha);
  return std::accumulate(sorted.begin(), sorted.begin() + k, 0.0) / k;
}

double EmpiricalVar(const std::vector<double>& values, double alpha) {
  const std::vector<double> sorted = SortedCopy(values, "VaR");
  RSD_CHECK(alpha > 0.0 && alpha <= 1.0, "alpha must lie in (0, 1], got {}", alpha);
  const auto n = static_cast<double>(sorted.size());
  const int rank = std::max(1, static_cast<int>(std::ceil(alpha * n - 1e-9)));
  return sorted[rank - 1];
}

double Mean(const std::vector<double>& values) {
  RSD_CHECK(!values.empty(), "mean of an empty set of returns is undefined");
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

double Median(const std::vector<double>& values) {
  const std::vector<double> sorted = SortedCopy(values, "median");
  const size_t n = sorted.size();
  return n % 2 == 1 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
}

double StdDev(const std::vector<double>& values) {
  if (values.size() < 2) return 0.0;
  const double m = Mean(values);
  double ss = 0.0;
  for (double v : values) ss += (v - m) * (v - m);
  return std::sqrt(ss / static_cast<double>(values.size() - 1));
}

ReturnStats SummarizeReturns(const std::vector<double>& values, double alpha) {
  ReturnStats s;
  s.count = static_cast<int>(values.size());
  s.alpha = alpha;
  s.mean = Mean(values);
  s.median = Median(values);
  s.min = *std::min_element(values.begin(), values.end());
  s.max = *std::max_element(values.begin(), values.end());
  s.std = StdDev(values);
  s.cvar = EmpiricalCvar(values, alpha);
  s.var = EmpiricalVar(values, alpha);
  s.tail_count = TailCount(values.size(), alpha);
  s.tail_clamped = std::floor(alpha * static_cast<double>(values.size()) + 1e-9) < 1.0;
  return s;
}

}  // namespace rsd::risk
