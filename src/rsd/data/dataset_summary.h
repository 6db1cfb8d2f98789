// DatasetSummary: what `rsd data info` prints about an offline dataset.
//
//   rsd::data::DatasetSummary s = rsd::data::Summarize(dataset);
//   std::cout << rsd::data::FormatSummary(s, "data/pointmass.h5");
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "rsd/data/offline_dataset.h"
#include "rsd/risk/return_metrics.h"

namespace rsd::data {

struct DatasetSummary {
  int64_t transitions = 0;
  int obs_dim = 0;
  int act_dim = 0;
  int64_t episodes = 0;
  int64_t terminal_episodes = 0;  // episodes that end in a true terminal
  double mean_length = 0;
  risk::ReturnStats returns;      // undiscounted episode returns, CVaR at α = 0.1
  int64_t penalties = -1;         // rows with infos/penalized set; −1 when the column is absent
  int64_t violations = -1;        // rows with infos/risky set; −1 when absent
  // How many episodes those rows fall in (−1 when the column is absent): a critic learns a risky
  // region's tail from these episodes alone, however many rows they have (issue #20's coverage).
  int64_t episodes_with_penalties = -1;
  int64_t episodes_with_violations = -1;
  bool has_next_observations = false;
  std::map<std::string, std::string> metadata;
};

DatasetSummary Summarize(const OfflineDataset& dataset);
std::string FormatSummary(const DatasetSummary& summary, const std::string& source);

}  // namespace rsd::data
