#include "rsd/eval/metrics.h"

#include "rsd/risk/return_metrics.h"

namespace rsd::eval {

EpisodeMetrics ComputeMetrics(const std::vector<EpisodeRecord>& episodes) {
  EpisodeMetrics m;
  m.episodes = static_cast<int>(episodes.size());
  std::vector<double> returns;
  for (const EpisodeRecord& e : episodes) {
    returns.push_back(e.episode_return);
    m.violations += e.violations;
    m.penalties += e.penalties;
    m.length += e.length;
    m.goal_reached += e.reached_goal ? 1 : 0;
    m.fell += e.terminated && !e.reached_goal ? 1 : 0;
    m.timed_out += e.terminated ? 0 : 1;
  }
  const risk::ReturnStats s = risk::SummarizeReturns(returns, 0.1);
  m.mean = s.mean;
  m.median = s.median;
  m.cvar = s.cvar;
  m.cvar_clamped = s.tail_clamped;
  const double n = static_cast<double>(m.episodes);
  m.violations /= n;
  m.penalties /= n;
  m.length /= n;
  m.goal_reached /= n;
  m.fell /= n;
  m.timed_out /= n;
  return m;
}

SeedAggregate Aggregate(const std::vector<EpisodeMetrics>& per_seed) {
  SeedAggregate a;
  a.seeds = static_cast<int>(per_seed.size());
  const auto spread = [&](double EpisodeMetrics::*field) {
    std::vector<double> v;
    for (const auto& m : per_seed) v.push_back(m.*field);
    return MetricSpread{risk::Mean(v), risk::StdDev(v)};
  };
  a.mean = spread(&EpisodeMetrics::mean);
  a.median = spread(&EpisodeMetrics::median);
  a.cvar = spread(&EpisodeMetrics::cvar);
  a.violations = spread(&EpisodeMetrics::violations);
  a.penalties = spread(&EpisodeMetrics::penalties);
  a.length = spread(&EpisodeMetrics::length);
  a.goal_reached = spread(&EpisodeMetrics::goal_reached);
  a.fell = spread(&EpisodeMetrics::fell);
  a.timed_out = spread(&EpisodeMetrics::timed_out);
  return a;
}

nlohmann::json ToJson(const EpisodeMetrics& m) {
  return {{"episodes", m.episodes},     {"mean", m.mean},           {"median", m.median},
          {"cvar_0.1", m.cvar},         {"violations", m.violations}, {"penalties", m.penalties},
          {"length", m.length},         {"goal_reached", m.goal_reached}, {"fell", m.fell},
          {"timed_out", m.timed_out},   {"cvar_clamped", m.cvar_clamped}};
}

nlohmann::json ToJson(const SeedAggregate& a) {
  const auto pair = [](const MetricSpread& s) { return nlohmann::json{{"mean", s.mean}, {"std", s.std}}; };
  return {{"seeds", a.seeds},          {"mean", pair(a.mean)},
          {"median", pair(a.median)},  {"cvar_0.1", pair(a.cvar)},
          {"violations", pair(a.violations)}, {"penalties", pair(a.penalties)},
          {"length", pair(a.length)},  {"goal_reached", pair(a.goal_reached)},
          {"fell", pair(a.fell)},      {"timed_out", pair(a.timed_out)}};
}

}  // namespace rsd::eval
