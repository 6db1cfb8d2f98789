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
  // How episodes ended, as fractions that sum to 1: at the goal (navigation), terminated without
  // reaching a goal (a locomotion robot fell over), or cut by the time limit.
  double goal_reached = 0, fell = 0, timed_out = 0;
  bool cvar_clamped = false;              // fewer than 10 episodes: one used for CVaR
};

EpisodeMetrics ComputeMetrics(const std::vector<EpisodeRecord>& episodes);

// mean and sample std over seeds of each metric.
struct MetricSpread {
  double mean = 0, std = 0;
};
struct SeedAggregate {
  int seeds = 0;
  MetricSpread mean, median, cvar, violations, penalties, length, goal_reached, fell, timed_out;
};

SeedAggregate Aggregate(const std::vector<EpisodeMetrics>& per_seed);

nlohmann::json ToJson(const EpisodeMetrics& m);
nlohmann::json ToJson(const SeedAggregate& a);

}  // namespace rsd::eval
