// Minari dataset reading: one HDF5 group per episode, observations with one more row than actions.
#include <nlohmann/json.hpp>

#include <algorithm>

#include "rsd/core/atomic_file.h"
#include "rsd/core/error.h"
#include "rsd/data/dataset_io.h"
#include "rsd/data/hdf5_file.h"

namespace rsd::data {
namespace {

// "episode_12" → 12; anything else sorts last by name.
int64_t EpisodeNumber(const std::string& name) {
  const size_t underscore = name.rfind('_');
  if (underscore == std::string::npos) return INT64_MAX;
  try {
    return std::stoll(name.substr(underscore + 1));
  } catch (const std::exception&) {
    return INT64_MAX;
  }
}

void ReadMetadataJson(const std::filesystem::path& json_path, OfflineDataset& d) {
  if (!std::filesystem::exists(json_path)) return;
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(core::ReadFile(json_path));
  } catch (const nlohmann::json::exception& e) {
    RSD_FAIL("Minari metadata {} is not valid JSON: {}", json_path.string(), e.what());
  }
  RSD_CHECK(meta.is_object(), "Minari metadata {} must be a JSON object", json_path.string());
  for (const auto& [key, value] : meta.items()) {
    d.metadata["minari_" + key] = value.is_string() ? value.get<std::string>() : value.dump();
  }
}

}  // namespace

OfflineDataset LoadMinari(const std::filesystem::path& path) {
  std::filesystem::path main_file = path;
  if (std::filesystem::is_directory(path)) {
    main_file = path / "data" / "main_data.hdf5";
    if (!std::filesystem::exists(main_file)) main_file = path / "main_data.hdf5";
  }
  RSD_CHECK(std::filesystem::exists(main_file),
            "Minari dataset {}: no data/main_data.hdf5 inside; point at the dataset folder",
            path.string());
  const Hdf5File file = Hdf5File::Open(main_file);
  std::vector<std::string> names = file.Members("/");
  std::sort(names.begin(), names.end(), [](const std::string& a, const std::string& b) {
    const int64_t na = EpisodeNumber(a), nb = EpisodeNumber(b);
    return na != nb ? na < nb : a < b;
  });

  OfflineDataset d;
  for (const std::string& name : names) {
    if (!file.IsGroup(name)) continue;
    const std::string g = name + "/";
    RSD_CHECK(!file.IsGroup(g + "observations"),
              "Minari dataset {}: episode '{}' has dictionary observations; rsd reads flat Box "
              "observation spaces only",
              main_file.string(), name);
    const NumericArray<float> obs = file.ReadFloats(g + "observations");
    const NumericArray<float> act = file.ReadFloats(g + "actions");
    const NumericArray<float> rew = file.ReadFloats(g + "rewards");
    const NumericArray<uint8_t> term = file.ReadFlags(g + "terminations");
    const NumericArray<uint8_t> trunc = file.ReadFlags(g + "truncations");
    RSD_CHECK(obs.dims.size() == 2 && act.dims.size() == 2,
              "Minari dataset {}: '{}' observations and actions must be matrices", main_file.string(),
              name);
    const int64_t steps = act.rows();
    RSD_CHECK(obs.rows() == steps + 1,
              "Minari dataset {}: key '{}observations' has {} rows, expected actions + 1 = {}",
              main_file.string(), g, obs.rows(), steps + 1);
    RSD_CHECK(rew.rows() == steps && term.rows() == steps && trunc.rows() == steps,
              "Minari dataset {}: episode '{}' has {} actions but {} rewards, {} terminations, {} "
              "truncations",
              main_file.string(), name, steps, rew.rows(), term.rows(), trunc.rows());
    if (d.obs_dim == 0) {
      d.obs_dim = static_cast<int>(obs.width());
      d.act_dim = static_cast<int>(act.width());
    }
    RSD_CHECK(obs.width() == d.obs_dim && act.width() == d.act_dim,
              "Minari dataset {}: episode '{}' has widths {}/{}, earlier episodes {}/{}",
              main_file.string(), name, obs.width(), act.width(), d.obs_dim, d.act_dim);
    for (int64_t t = 0; t < steps; ++t) {
      const auto* o = obs.values.data() + t * d.obs_dim;
      d.observations.insert(d.observations.end(), o, o + d.obs_dim);
      d.next_observations.insert(d.next_observations.end(), o + d.obs_dim, o + 2 * d.obs_dim);
      const auto* a = act.values.data() + t * d.act_dim;
      d.actions.insert(d.actions.end(), a, a + d.act_dim);
      d.rewards.push_back(rew.values[t]);
      d.terminals.push_back(term.values[t]);
      // An episode that ends with neither flag (Minari allows it) still ends here: mark a timeout.
      const bool last = t + 1 == steps;
      d.timeouts.push_back(trunc.values[t] != 0 || (last && term.values[t] == 0) ? 1 : 0);
    }
  }
  RSD_CHECK(d.size() > 0, "Minari dataset {} holds no episodes", main_file.string());
  ReadMetadataJson(main_file.parent_path() / "metadata.json", d);
  d.metadata["source_format"] = "minari";
  d.Validate(main_file.string());
  return d;
}

}  // namespace rsd::data
