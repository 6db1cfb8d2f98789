#include "rsd/data/offline_dataset.h"

#include <cmath>

#include "rsd/core/error.h"

namespace rsd::data {
namespace {

void CheckFinite(const std::vector<float>& column, int64_t width, const std::string& key,
                 const std::string& source) {
  for (size_t i = 0; i < column.size(); ++i) {
    RSD_CHECK(std::isfinite(column[i]), "dataset {}: key '{}' has a non-finite value ({}) at row {}{}",
              source, key, column[i], static_cast<int64_t>(i) / width,
              width > 1 ? fmt::format(", column {}", static_cast<int64_t>(i) % width) : "");
  }
}

void CheckRows(size_t actual, int64_t width, int64_t rows, const std::string& key,
               const std::string& source) {
  RSD_CHECK(static_cast<int64_t>(actual) == rows * width,
            "dataset {}: key '{}' has {} rows, 'rewards' has {}", source, key,
            width > 0 ? static_cast<int64_t>(actual) / width : 0, rows);
}

}  // namespace

std::vector<Episode> OfflineDataset::Episodes() const {
  std::vector<Episode> episodes;
  const int64_t n = size();
  int64_t begin = 0;
  for (int64_t i = 0; i < n; ++i) {
    bool ends = terminals[i] != 0 || timeouts[i] != 0 || i + 1 == n;
    if (!ends && has_next_observations()) {
      // A replay buffer may be cut without a flag: the next row does not continue this one.
      const float* next = NextObservation(i);
      const float* following = Observation(i + 1);
      for (int d = 0; d < obs_dim && !ends; ++d) ends = next[d] != following[d];
    }
    if (ends) {
      episodes.push_back(Episode{begin, i + 1, terminals[i] != 0});
      begin = i + 1;
    }
  }
  return episodes;
}

void OfflineDataset::Validate(const std::string& source) const {
  const int64_t rows = size();
  RSD_CHECK(rows > 0, "dataset {} holds no transitions", source);
  RSD_CHECK(obs_dim > 0 && act_dim > 0, "dataset {}: observation and action widths must be positive",
            source);
  CheckRows(observations.size(), obs_dim, rows, "observations", source);
  CheckRows(actions.size(), act_dim, rows, "actions", source);
  CheckRows(terminals.size(), 1, rows, "terminals", source);
  CheckRows(timeouts.size(), 1, rows, "timeouts", source);
  if (has_next_observations()) CheckRows(next_observations.size(), obs_dim, rows, "next_observations", source);
  for (const auto& [name, column] : infos) CheckRows(column.size(), 1, rows, "infos/" + name, source);

  CheckFinite(observations, obs_dim, "observations", source);
  CheckFinite(actions, act_dim, "actions", source);
  CheckFinite(rewards, 1, "rewards", source);
  CheckFinite(next_observations, obs_dim, "next_observations", source);
  for (const auto& [name, column] : infos) CheckFinite(column, 1, "infos/" + name, source);
  for (int64_t i = 0; i < rows; ++i) {
    RSD_CHECK(terminals[i] <= 1 && timeouts[i] <= 1,
              "dataset {}: terminals/timeouts must be 0 or 1, row {} has {}/{}", source, i,
              terminals[i], timeouts[i]);
  }
}

void OfflineDataset::ValidateActionBounds(double low, double high, const std::string& source) const {
  // A float32 copy of a bound can sit one ulp outside the double bound; allow that much.
  const double slack = 1e-6 * std::max(1.0, std::max(std::abs(low), std::abs(high)));
  for (size_t i = 0; i < actions.size(); ++i) {
    RSD_CHECK(actions[i] >= low - slack && actions[i] <= high + slack,
              "dataset {}: key 'actions' row {} column {} is {}, outside the declared bounds [{}, {}]",
              source, static_cast<int64_t>(i) / act_dim, static_cast<int64_t>(i) % act_dim,
              actions[i], low, high);
  }
}

std::vector<double> EpisodeReturns(const OfflineDataset& dataset) {
  std::vector<double> returns;
  for (const Episode& e : dataset.Episodes()) {
    double total = 0.0;
    for (int64_t i = e.begin; i < e.end; ++i) total += dataset.rewards[i];
    returns.push_back(total);
  }
  return returns;
}

}  // namespace rsd::data
