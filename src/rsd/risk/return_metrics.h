// Tail metrics over episode returns, as BENCHMARKS.md's evaluation protocol defines them.
//
//   std::vector<double> returns = ...;            // one undiscounted return per episode
//   rsd::risk::ReturnStats s = rsd::risk::SummarizeReturns(returns, 0.1);
//   // s.mean, s.median, s.cvar (mean of the lowest floor(0.1·N), at least 1), s.var
#pragma once

#include <vector>

namespace rsd::risk {

// Mean of the lowest max(1, floor(α·N)) values. Never NaN for a non-empty input.
double EmpiricalCvar(const std::vector<double>& values, double alpha);
// The lower α-quantile: the value at ascending rank max(1, ceil(α·N)) (1-based).
double EmpiricalVar(const std::vector<double>& values, double alpha);
double Mean(const std::vector<double>& values);
// Median: the middle value, or the mean of the two middle values for even N.
double Median(const std::vector<double>& values);
// Sample standard deviation (N−1); 0 for fewer than two values.
double StdDev(const std::vector<double>& values);

struct ReturnStats {
  int count = 0;
  double mean = 0, median = 0, min = 0, max = 0, std = 0;
  double alpha = 0.1;
  double cvar = 0;  // EmpiricalCvar(values, alpha)
  double var = 0;   // EmpiricalVar(values, alpha)
  int tail_count = 0;     // how many values the CVaR averaged
  bool tail_clamped = false;  // true when floor(α·N) < 1 and one value was used instead
};

ReturnStats SummarizeReturns(const std::vector<double>& values, double alpha = 0.1);

}  // namespace rsd::risk
