// Reading and writing offline datasets: D4RL-layout HDF5 files and Minari dataset folders.
//
// D4RL layout (BENCHMARKS.md): flat datasets observations [S, obs], actions [S, act], rewards [S],
// terminals [S], timeouts [S], optional next_observations [S, obs]; rsd's per-row extras under
// infos/ and provenance strings under metadata/. Minari: <dir>/data/main_data.hdf5 with one group
// per episode (observations holding N+1 rows) and <dir>/data/metadata.json.
//
//   rsd::data::OfflineDataset d = rsd::data::LoadDataset("data/pointmass.h5");  // or a Minari dir
//   rsd::data::SaveD4rl(d, "data/copy.h5");                                     // atomic
#pragma once

#include <filesystem>

#include "rsd/data/offline_dataset.h"

namespace rsd::data {

// Reads and validates a D4RL-layout file. Every malformed case is an rsd::Error naming the file,
// the key and (for values) the row. If metadata/act_low and metadata/act_high are present the
// actions are checked against them.
OfflineDataset LoadD4rl(const std::filesystem::path& path);

// Writes atomically (temporary file, then rename): a failed write leaves any old file intact.
void SaveD4rl(const OfflineDataset& dataset, const std::filesystem::path& path);

// Reads a Minari dataset folder (or its main_data.hdf5 directly).
OfflineDataset LoadMinari(const std::filesystem::path& path);

// Writes a Minari dataset folder that `minari.load_dataset(dataset_id)` reads (with the folder at
// $MINARI_DATASETS_PATH/<dataset_id>): <dir>/data/main_data.hdf5 (one group per episode,
// observations with the final next observation, rsd's per-row infos under infos/) and
// <dir>/data/metadata.json (Box spaces from the data's widths and action bounds, the rsd
// environment's Gymnasium id, provenance). Needs next_observations; written to a temporary folder
// and renamed, so a failed export leaves nothing half-written. An existing <dir> is an error.
void SaveMinari(const OfflineDataset& dataset, const std::filesystem::path& dir, const std::string& dataset_id);

// A directory or a Minari main_data.hdf5 goes to LoadMinari, any other file to LoadD4rl.
OfflineDataset LoadDataset(const std::filesystem::path& path);

}  // namespace rsd::data
