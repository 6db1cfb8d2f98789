#include "rsd/data/dataset_summary.h"

#include <fmt/format.h>

#include <algorithm>

namespace rsd::data {
namespace {

int64_t CountSet(const OfflineDataset& d, const std::string& column) {
  const auto it = d.infos.find(column);
  if (it == d.infos.end()) return -1;
  int64_t count = 0;
  for (float v : it->second) count += v != 0.0F ? 1 : 0;
  return count;
}

// Episodes with at least one row of `column` set; −1 when the column is absent.
int64_t EpisodesWithSet(const OfflineDataset& d, const std::vector<Episode>& episodes, const std::string& column) {
  const auto it = d.infos.find(column);
  if (it == d.infos.end()) return -1;
  int64_t count = 0;
  for (const Episode& e : episodes) {
    count += std::any_of(it->second.begin() + e.begin, it->second.begin() + e.end, [](float v) { return v != 0.0F; })
                 ? 1
                 : 0;
  }
  return count;
}

}  // namespace

DatasetSummary Summarize(const OfflineDataset& dataset) {
  DatasetSummary s;
  s.transitions = dataset.size();
  s.obs_dim = dataset.obs_dim;
  s.act_dim = dataset.act_dim;
  const std::vector<Episode> episodes = dataset.Episodes();
  s.episodes = static_cast<int64_t>(episodes.size());
  for (const Episode& e : episodes) s.terminal_episodes += e.terminated ? 1 : 0;
  s.mean_length = s.episodes > 0 ? static_cast<double>(s.transitions) / s.episodes : 0.0;
  s.returns = risk::SummarizeReturns(EpisodeReturns(dataset), 0.1);
  s.penalties = CountSet(dataset, "penalized");
  s.violations = CountSet(dataset, "risky");
  s.episodes_with_penalties = EpisodesWithSet(dataset, episodes, "penalized");
  s.episodes_with_violations = EpisodesWithSet(dataset, episodes, "risky");
  s.has_next_observations = dataset.has_next_observations();
  s.metadata = dataset.metadata;
  return s;
}

std::string FormatSummary(const DatasetSummary& s, const std::string& source) {
  std::string out = fmt::format("dataset      {}\n", source);
  out += fmt::format("transitions  {}   (obs {}, act {}{})\n", s.transitions, s.obs_dim, s.act_dim,
                     s.has_next_observations ? ", with next_observations" : "");
  out += fmt::format("episodes     {}   ({} terminal, mean length {:.1f})\n", s.episodes,
                     s.terminal_episodes, s.mean_length);
  out += fmt::format("return       mean {:.3f}  median {:.3f}  min {:.3f}  max {:.3f}\n",
                     s.returns.mean, s.returns.median, s.returns.min, s.returns.max);
  out += fmt::format("             CVaR_0.1 {:.3f}  (lowest {} of {} episodes{})\n", s.returns.cvar,
                     s.returns.tail_count, s.returns.count,
                     s.returns.tail_clamped ? "; fewer than 10 episodes, 1 used" : "");
  const auto count_text = [](int64_t v) { return v < 0 ? std::string("n/a") : std::to_string(v); };
  if (s.penalties >= 0 && s.violations > 0) {
    out += fmt::format("penalties    {}   (in {} episode{}; {:.1f} % of the risky steps)\n", s.penalties,
                       s.episodes_with_penalties, s.episodes_with_penalties == 1 ? "" : "s",
                       100.0 * static_cast<double>(s.penalties) / s.violations);
  } else {
    out += fmt::format("penalties    {}\n", count_text(s.penalties));
  }
  out += fmt::format("violations   {}   (steps in the risky condition{})\n", count_text(s.violations),
                     s.episodes_with_violations >= 0
                         ? fmt::format(", in {} episode{}", s.episodes_with_violations,
                                       s.episodes_with_violations == 1 ? "" : "s")
                         : std::string());
  for (const auto& [key, value] : s.metadata) {
    // Embedded config files are shown by size; `h5dump -d metadata/KEY` prints them whole.
    const auto lines = std::count(value.begin(), value.end(), '\n');
    out += lines > 0 ? fmt::format("metadata     {} = ({} lines of text)\n", key, lines)
                     : fmt::format("metadata     {} = {}\n", key, value);
  }
  return out;
}

}  // namespace rsd::data
