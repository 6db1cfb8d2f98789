// Helpers shared by the tests: temporary directories and small synthetic datasets.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <vector>
#include <string>

#include "rsd/core/error.h"
#include "temp_dir.h"
#include "rsd/core/rng.h"
#include "rsd/core/atomic_file.h"
#include "rsd/data/hdf5_file.h"
#include "rsd/data/offline_dataset.h"

namespace rsd::testing {

// train_log.csv without its one wall-clock column (steps_per_s), which no two runs share.
inline std::string LogWithoutTimings(const std::filesystem::path& path) {
  std::istringstream in(core::ReadFile(path));
  std::string line, out;
  int timing_column = -1;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    if (timing_column < 0) {
      timing_column = static_cast<int>(std::find(cells.begin(), cells.end(), "steps_per_s") - cells.begin());
    }
    for (size_t c = 0; c < cells.size(); ++c) {
      if (static_cast<int>(c) != timing_column) out += cells[c] + ",";
    }
    out += "\n";
  }
  return out;
}

// A run killed between checkpoints: its directory holds the checkpoints up to the last one
// written (step 4), and log rows past it (steps 6 and 9, written before the kill). Resuming must
// reproduce the uninterrupted run exactly: weights, optimizer and generator state (the checkpoint
// files byte for byte) and every train_log.csv row — including the row at step 6, whose window
// (steps 4–6) straddles the checkpoint, so the partial window sums must travel in the checkpoint.


// A dataset of `episodes` episodes with random lengths in [1, max_len]; each one ends in a
// terminal or a timeout at random. Observations encode (episode, step) so tests can check
// which episode a row belongs to: obs[0] = episode index, obs[1] = step.
inline data::OfflineDataset RandomEpisodes(uint64_t seed, int episodes, int max_len,
                                           int obs_dim = 3, int act_dim = 2) {
  core::Rng rng(seed);
  data::OfflineDataset d;
  d.obs_dim = obs_dim;
  d.act_dim = act_dim;
  for (int e = 0; e < episodes; ++e) {
    const int len = 1 + static_cast<int>(rng.UniformInt(max_len));
    const bool terminal = rng.Bernoulli(0.5);
    for (int t = 0; t < len; ++t) {
      d.observations.push_back(static_cast<float>(e));
      d.observations.push_back(static_cast<float>(t));
      for (int k = 2; k < obs_dim; ++k) d.observations.push_back(static_cast<float>(rng.Normal()));
      for (int k = 0; k < act_dim; ++k) d.actions.push_back(static_cast<float>(rng.Uniform(-1, 1)));
      d.rewards.push_back(static_cast<float>(rng.Normal()));
      const bool last = t + 1 == len;
      d.terminals.push_back(last && terminal ? 1 : 0);
      d.timeouts.push_back(last && !terminal ? 1 : 0);
    }
  }
  return d;
}

// Expects `statement` to throw rsd::Error whose message contains `fragment`.
#define RSD_EXPECT_ERROR(statement, fragment)                                            \
  do {                                                                                   \
    try {                                                                                \
      statement;                                                                         \
      ADD_FAILURE() << "expected rsd::Error containing \"" << (fragment) << "\"";        \
    } catch (const ::rsd::Error& e) {                                                    \
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();    \
    }                                                                                    \
  } while (false)

// Writes a two-episode Minari dataset: episode_0 with 3 steps ending in a termination, episode_1
// with 2 steps ending in a truncation. obs[t] = (10·e + t, −t).
inline void WriteMinari(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir / "data");
  data::Hdf5File f = data::Hdf5File::Create(dir / "data" / "main_data.hdf5", "main_data.hdf5");
  const int lengths[2] = {3, 2};
  // Written in reverse order on purpose: the reader must order episodes by number.
  for (int e = 1; e >= 0; --e) {
    const std::string g = "episode_" + std::to_string(e);
    f.CreateGroup(g);
    const int n = lengths[e];
    std::vector<float> obs, act, rew;
    for (int t = 0; t <= n; ++t) {
      obs.push_back(static_cast<float>(10 * e + t));
      obs.push_back(static_cast<float>(-t));
    }
    for (int t = 0; t < n; ++t) {
      act.push_back(0.5F);
      rew.push_back(static_cast<float>(t));
    }
    std::vector<uint8_t> term(n, 0), trunc(n, 0);
    (e == 0 ? term : trunc)[n - 1] = 1;
    f.WriteFloats(g + "/observations", obs, {static_cast<hsize_t>(n + 1), 2});
    f.WriteFloats(g + "/actions", act, {static_cast<hsize_t>(n), 1});
    f.WriteFloats(g + "/rewards", rew, {static_cast<hsize_t>(n)});
    f.WriteFlags(g + "/terminations", term);
    f.WriteFlags(g + "/truncations", trunc);
  }
  core::WriteFileAtomic(dir / "data" / "metadata.json",
                        R"({"dataset_id": "pointmaze/test-v0", "total_steps": 5})");
}

}  // namespace rsd::testing
