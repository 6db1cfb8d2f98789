// D4RL-layout HDF5 reading and writing.
#include "rsd/core/atomic_file.h"
#include "rsd/core/error.h"
#include "rsd/data/dataset_io.h"
#include "rsd/data/hdf5_file.h"

#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <optional>

namespace rsd::data {
namespace {

// Reads a [S] column; a trailing singleton axis ([S, 1], as some writers store rewards) is accepted.
std::vector<float> ReadColumn(const Hdf5File& file, const std::string& key) {
  NumericArray<float> a = file.ReadFloats(key);
  const bool column = a.dims.size() == 1 || (a.dims.size() == 2 && a.dims[1] == 1);
  RSD_CHECK(column, "dataset {}: key '{}' has rank {} (shape {}), expected a column [S]",
            file.name(), key, a.dims.size(), fmt::join(a.dims, "x"));
  return std::move(a.values);
}

std::vector<uint8_t> ReadFlagColumn(const Hdf5File& file, const std::string& key) {
  NumericArray<uint8_t> a = file.ReadFlags(key);
  const bool column = a.dims.size() == 1 || (a.dims.size() == 2 && a.dims[1] == 1);
  RSD_CHECK(column, "dataset {}: key '{}' has rank {}, expected a column [S]", file.name(), key,
            a.dims.size());
  return std::move(a.values);
}

std::vector<float> ReadMatrix(const Hdf5File& file, const std::string& key, int* width) {
  NumericArray<float> a = file.ReadFloats(key);
  RSD_CHECK(a.dims.size() == 2, "dataset {}: key '{}' has rank {}, expected a matrix [S, dim]",
            file.name(), key, a.dims.size());
  *width = static_cast<int>(a.dims[1]);
  return std::move(a.values);
}

void CheckRowCount(const Hdf5File& file, const std::string& key, size_t values, int width,
                   size_t rows) {
  const size_t key_rows = width > 0 ? values / static_cast<size_t>(width) : 0;
  RSD_CHECK(key_rows == rows, "dataset {}: key '{}' has {} rows, 'observations' has {}",
            file.name(), key, key_rows, rows);
}

}  // namespace

OfflineDataset LoadD4rl(const std::filesystem::path& path) {
  const Hdf5File file = Hdf5File::Open(path);
  OfflineDataset d;
  d.observations = ReadMatrix(file, "observations", &d.obs_dim);
  const size_t rows = d.obs_dim > 0 ? d.observations.size() / d.obs_dim : 0;
  d.actions = ReadMatrix(file, "actions", &d.act_dim);
  CheckRowCount(file, "actions", d.actions.size(), d.act_dim, rows);
  d.rewards = ReadColumn(file, "rewards");
  CheckRowCount(file, "rewards", d.rewards.size(), 1, rows);
  d.terminals = ReadFlagColumn(file, "terminals");
  CheckRowCount(file, "terminals", d.terminals.size(), 1, rows);
  // Old D4RL files lack timeouts: then only terminals (and the last row) end episodes.
  d.timeouts = file.HasLink("timeouts") ? ReadFlagColumn(file, "timeouts")
                                        : std::vector<uint8_t>(rows, 0);
  CheckRowCount(file, "timeouts", d.timeouts.size(), 1, rows);
  if (file.HasLink("next_observations")) {
    int width = 0;
    d.next_observations = ReadMatrix(file, "next_observations", &width);
    RSD_CHECK(width == d.obs_dim, "dataset {}: 'next_observations' has width {}, 'observations' {}",
              file.name(), width, d.obs_dim);
    CheckRowCount(file, "next_observations", d.next_observations.size(), width, rows);
  }
  if (file.IsGroup("infos")) {
    for (const std::string& name : file.Members("infos")) {
      const std::string key = "infos/" + name;
      if (file.IsGroup(key)) continue;  // nested info groups (e.g. D4RL's qpos) are not per-row columns
      NumericArray<float> column = file.ReadFloats(key);
      if (column.dims.size() != 1) continue;  // only scalar per-row infos are kept
      CheckRowCount(file, key, column.values.size(), 1, rows);
      d.infos[name] = std::move(column.values);
    }
  }
  if (file.IsGroup("metadata")) {
    // Provenance keeps strings, numbers and booleans (as text); D4RL's files also hold arrays and
    // groups of them (metadata/policy/*: the behaviour policy's weights), skipped with a note.
    std::vector<std::string> skipped;
    for (const std::string& name : file.Members("metadata")) {
      const std::string key = "metadata/" + name;
      if (file.IsGroup(key)) {
        skipped.push_back(fmt::format("{} (a group of {})", key, file.Members(key).size()));
        continue;
      }
      std::string what;
      if (std::optional<std::string> text = file.ReadScalarText(key, &what)) {
        d.metadata[name] = *text;
      } else {
        skipped.push_back(fmt::format("{} ({})", key, what));
      }
    }
    if (!skipped.empty()) {
      spdlog::info("{}: metadata kept as provenance: strings, numbers and booleans; skipped {}", path.string(),
                   fmt::join(skipped, ", "));
    }
  }
  d.Validate(path.string());
  if (d.metadata.count("act_low") != 0 && d.metadata.count("act_high") != 0) {
    d.ValidateActionBounds(std::stod(d.metadata.at("act_low")), std::stod(d.metadata.at("act_high")),
                           path.string());
  }
  return d;
}

void SaveD4rl(const OfflineDataset& dataset, const std::filesystem::path& path) {
  dataset.Validate(path.string());
  core::WriteAtomic(path, [&](const std::filesystem::path& temp) {
    Hdf5File file = Hdf5File::Create(temp, path.string());
    const auto rows = static_cast<hsize_t>(dataset.size());
    file.WriteFloats("observations", dataset.observations,
                     {rows, static_cast<hsize_t>(dataset.obs_dim)});
    file.WriteFloats("actions", dataset.actions, {rows, static_cast<hsize_t>(dataset.act_dim)});
    file.WriteFloats("rewards", dataset.rewards, {rows});
    file.WriteFlags("terminals", dataset.terminals);
    file.WriteFlags("timeouts", dataset.timeouts);
    if (dataset.has_next_observations()) {
      file.WriteFloats("next_observations", dataset.next_observations,
                       {rows, static_cast<hsize_t>(dataset.obs_dim)});
    }
    if (!dataset.infos.empty()) file.CreateGroup("infos");
    for (const auto& [name, column] : dataset.infos) file.WriteFloats("infos/" + name, column, {rows});
    if (!dataset.metadata.empty()) file.CreateGroup("metadata");
    for (const auto& [name, value] : dataset.metadata) file.WriteString("metadata/" + name, value);
  });
}

OfflineDataset LoadDataset(const std::filesystem::path& path) {
  if (std::filesystem::is_directory(path) || path.filename() == "main_data.hdf5") {
    return LoadMinari(path);
  }
  return LoadD4rl(path);
}

}  // namespace rsd::data
