// Episode metrics of one evaluation (one trained seed) and their mean ± std over seeds, as the
// paper's tables report them (BENCHMARKS.md: mean, median, CVaR_0.1, violations).
#pragma once

#include <nlohmann/json.hpp>

#include <vector>

#include "rsd/eval/rollout.h"

namespace rsd::eval {

struct EpisodeMetrics {
  int episodes = 0;
  double mean = 0, median = 0, cvar = 0;  // CVaR_0.1 of episode returns
  double violations = 0;                  // mean per episode
  double penalties = 0;                   // mean per episode
  double length = 0;                      // mean episode length
  double success = 0;                     // fraction of episodes that terminated (reached the goal)
  bool cvar_clamped = false;              // fewer than 10 episodes: one used for CVaR
};

EpisodeMetrics ComputeMetrics(const std::vector<EpisodeRecord>& episodes);

// mean and sample std over seeds of each metric.
struct MetricSpread {
  double mean = 0, std = 0;
};
struct SeedAggregate {
  int seeds = 0;
  MetricSpread mean, median, cvar, violations, penalties, length, success;
};

SeedAggregate Aggregate(const std::vector<EpisodeMetrics>& per_seed);

nlohmann::json ToJson(const EpisodeMetrics& m);
nlohmann::json ToJson(const SeedAggregate& a);

}  // namespace rsd::eval
