// OfflineDataset: a flat table of transitions in D4RL's layout, with its episode structure.
//
// Row i holds (observations[i], actions[i], rewards[i], terminals[i], timeouts[i]) and optionally
// next_observations[i]. An episode ends at a row whose terminal or timeout flag is set, at the last
// row, and (when next_observations is present) wherever next_observations[i] differs from
// observations[i+1], which is how replay buffers that were cut without a flag still split cleanly.
// Extra per-row columns live in `infos` (e.g. "risky", "penalized", "cost"), provenance strings in
// `metadata`.
//
//   rsd::data::OfflineDataset d = rsd::data::LoadD4rl("data/pointmass.h5");
//   for (const rsd::data::Episode& e : d.Episodes()) { ... d.Observation(e.begin) ... }
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace rsd::data {

struct Episode {
  int64_t begin = 0;  // first row
  int64_t end = 0;    // one past the last row
  bool terminated = false;  // the last row is a true terminal (no future reward after it)
  int64_t length() const { return end - begin; }
};

struct OfflineDataset {
  int obs_dim = 0;
  int act_dim = 0;
  std::vector<float> observations;       // [S * obs_dim] row-major
  std::vector<float> actions;            // [S * act_dim]
  std::vector<float> rewards;            // [S]
  std::vector<uint8_t> terminals;        // [S] 0/1
  std::vector<uint8_t> timeouts;         // [S] 0/1
  std::vector<float> next_observations;  // [S * obs_dim] or empty
  std::map<std::string, std::vector<float>> infos;     // name → [S]
  std::map<std::string, std::string> metadata;         // provenance: env, seed, policy, version

  int64_t size() const { return static_cast<int64_t>(rewards.size()); }
  bool has_next_observations() const { return !next_observations.empty(); }
  const float* Observation(int64_t row) const { return observations.data() + row * obs_dim; }
  const float* Action(int64_t row) const { return actions.data() + row * act_dim; }
  const float* NextObservation(int64_t row) const {
    return next_observations.data() + row * obs_dim;
  }

  // Episode boundaries as described above, in row order.
  std::vector<Episode> Episodes() const;

  // Checks internal consistency: column lengths agree with size(), flags are 0/1, no NaN/inf in
  // any float column. `source` names the file in messages. Throws rsd::Error naming column and row.
  void Validate(const std::string& source) const;

  // Checks every action coordinate lies in [low, high]; the error names the row and column.
  void ValidateActionBounds(double low, double high, const std::string& source) const;
};

// Undiscounted return of each episode, in Episodes() order.
std::vector<double> EpisodeReturns(const OfflineDataset& dataset);

}  // namespace rsd::data
