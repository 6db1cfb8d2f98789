// Minari datasets, read and written: one HDF5 group per episode, observations with one more row
// than actions, and data/metadata.json.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>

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
    if (key == "rsd_metadata" && value.is_object()) continue;
    d.metadata["minari_" + key] = value.is_string() ? value.get<std::string>() : value.dump();
  }
  // An rsd export carries rsd's own provenance; a dataset recorded on an rsd environment names it
  // in env_spec. Either way rsd knows the task and the action bounds, as for its own files.
  if (meta.contains("rsd_metadata") && meta.at("rsd_metadata").is_object()) {
    for (const auto& [key, value] : meta.at("rsd_metadata").items()) {
      if (value.is_string()) d.metadata[key] = value.get<std::string>();
    }
  }
  try {
    if (d.metadata.count("env") == 0 && meta.contains("env_spec") && meta.at("env_spec").is_string()) {
      const nlohmann::json spec = nlohmann::json::parse(meta.at("env_spec").get<std::string>());
      if (spec.value("entry_point", "") == "rsd:RsdEnv" && spec.contains("kwargs")) {
        d.metadata["env"] = spec.at("kwargs").value("name", "");
      }
    }
    if (d.metadata.count("act_low") == 0 && meta.contains("action_space") && meta.at("action_space").is_string()) {
      const nlohmann::json space = nlohmann::json::parse(meta.at("action_space").get<std::string>());
      const std::vector<double> low = space.value("low", std::vector<double>{});
      const std::vector<double> high = space.value("high", std::vector<double>{});
      const bool uniform = !low.empty() && !high.empty() &&
                           std::all_of(low.begin(), low.end(), [&](double v) { return v == low.front(); }) &&
                           std::all_of(high.begin(), high.end(), [&](double v) { return v == high.front(); });
      // float32 spaces print 0.1 as 0.10000000149011612: keep the float's shortest text.
      if (uniform) {
        d.metadata["act_low"] = fmt::format("{}", static_cast<float>(low.front()));
        d.metadata["act_high"] = fmt::format("{}", static_cast<float>(high.front()));
      }
    }
  } catch (const nlohmann::json::exception&) {
    // Spaces or specs rsd cannot parse stay as the minari_* text above.
  }
}

// Minari's serialized Box (Python's json, which writes infinities as Infinity: nlohmann cannot).
std::string BoxSpace(int width, double low, double high) {
  const auto number = [](double v) {
    return std::isinf(v) ? std::string(v > 0 ? "Infinity" : "-Infinity") : fmt::format("{}", v);
  };
  std::vector<std::string> lows(static_cast<size_t>(width), number(low)), highs(static_cast<size_t>(width), number(high));
  return fmt::format(R"({{"type": "Box", "dtype": "float32", "shape": [{}], "low": [{}], "high": [{}]}})", width,
                     fmt::join(lows, ", "), fmt::join(highs, ", "));
}

// Gymnasium's ids of rsd's environments (python/rsd/__init__.py registers the same).
std::string GymId(const std::string& env) {
  static const std::map<std::string, std::string> ids = {
      {"risky-pointmass", "RiskyPointMass"}, {"risky-ant", "RiskyAnt"}, {"risky-halfcheetah", "RiskyHalfCheetah"},
      {"risky-hopper", "RiskyHopper"}, {"risky-walker2d", "RiskyWalker2d"}};
  const auto found = ids.find(env);
  return found == ids.end() ? "" : "rsd/" + found->second + "-v0";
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
    // Per-step infos that are numbers (Minari stores one per step, plus the reset's first when
    // it has steps + 1): rsd's risky / penalized / penalty_shift columns come back as infos/*.
    std::map<std::string, std::vector<float>> infos;
    if (file.IsGroup(g + "infos")) {
      for (const std::string& key : file.Members(g + "infos")) {
        if (file.IsGroup(g + "infos/" + key)) continue;
        const NumericArray<float> column = file.ReadFloats(g + "infos/" + key);
        if (column.dims.size() != 1 || (column.rows() != steps && column.rows() != steps + 1)) continue;
        infos[key].assign(column.values.end() - steps, column.values.end());
      }
    }
    if (d.size() == 0) {  // the first episode decides which info columns exist
      for (const auto& entry : infos) d.infos[entry.first];
    }
    for (auto& [key, column] : d.infos) {
      const auto found = infos.find(key);
      RSD_CHECK(found != infos.end(), "Minari dataset {}: episode '{}' lacks the info '{}' earlier episodes have",
                main_file.string(), name, key);
      column.insert(column.end(), found->second.begin(), found->second.end());
    }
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

void SaveMinari(const OfflineDataset& d, const std::filesystem::path& dir, const std::string& dataset_id) {
  namespace fs = std::filesystem;
  RSD_CHECK(d.has_next_observations(), "a Minari dataset stores each episode's last next observation; this dataset "
            "has no next_observations");
  RSD_CHECK(!fs::exists(dir), "{} exists already; export into a new folder (Minari's layout is "
            "$MINARI_DATASETS_PATH/<namespace>/<name>-v<N>)", dir.string());
  const fs::path staging = dir.string() + ".partial";
  fs::remove_all(staging);
  fs::create_directories(staging / "data");
  const std::vector<Episode> episodes = d.Episodes();
  {
    Hdf5File file = Hdf5File::Create(staging / "data" / "main_data.hdf5", (dir / "data" / "main_data.hdf5").string());
    for (size_t e = 0; e < episodes.size(); ++e) {
      const Episode& ep = episodes[e];
      const int64_t n = ep.end - ep.begin;
      const std::string g = fmt::format("episode_{}", e);
      file.CreateGroup(g);
      std::vector<float> obs(d.observations.begin() + ep.begin * d.obs_dim, d.observations.begin() + ep.end * d.obs_dim);
      obs.insert(obs.end(), d.NextObservation(ep.end - 1), d.NextObservation(ep.end - 1) + d.obs_dim);
      file.WriteFloats(g + "/observations", obs, {static_cast<hsize_t>(n + 1), static_cast<hsize_t>(d.obs_dim)});
      file.WriteFloats(g + "/actions",
                       std::vector<float>(d.actions.begin() + ep.begin * d.act_dim, d.actions.begin() + ep.end * d.act_dim),
                       {static_cast<hsize_t>(n), static_cast<hsize_t>(d.act_dim)});
      file.WriteFloats(g + "/rewards", std::vector<float>(d.rewards.begin() + ep.begin, d.rewards.begin() + ep.end),
                       {static_cast<hsize_t>(n)});
      file.WriteFlags(g + "/terminations",
                      std::vector<uint8_t>(d.terminals.begin() + ep.begin, d.terminals.begin() + ep.end));
      std::vector<uint8_t> truncations(d.timeouts.begin() + ep.begin, d.timeouts.begin() + ep.end);
      // rsd's last episode may end with neither flag (a buffer cut mid-episode): Minari needs an end.
      if (truncations.back() == 0 && d.terminals[static_cast<size_t>(ep.end - 1)] == 0) truncations.back() = 1;
      file.WriteFlags(g + "/truncations", truncations);
      file.CreateGroup(g + "/infos");
      for (const auto& [key, column] : d.infos) {
        file.WriteFloats(g + "/infos/" + key, std::vector<float>(column.begin() + ep.begin, column.begin() + ep.end),
                         {static_cast<hsize_t>(n)});
      }
      file.WriteIntAttribute(g, "id", static_cast<int64_t>(e));
      file.WriteIntAttribute(g, "total_steps", n);
    }
  }
  const auto meta_value = [&](const char* key, const char* fallback) {
    const auto found = d.metadata.find(key);
    return found == d.metadata.end() ? std::string(fallback) : found->second;
  };
  const std::string env = meta_value("env", "");
  nlohmann::json rsd_metadata = nlohmann::json::object();
  for (const auto& [key, value] : d.metadata) rsd_metadata[key] = value;
  nlohmann::json meta = {
      {"dataset_id", dataset_id},
      {"total_episodes", episodes.size()},
      {"total_steps", d.size()},
      {"data_format", "hdf5"},
      {"minari_version", "0.5.4"},
      {"observation_space", BoxSpace(d.obs_dim, -INFINITY, INFINITY)},
      {"action_space", BoxSpace(d.act_dim, std::stod(meta_value("act_low", "-1")), std::stod(meta_value("act_high", "1")))},
      {"algorithm_name", meta_value("behavior_policy", "unknown")},
      {"author", {"rsd"}},
      {"author_email", {"unknown"}},
      {"code_permalink", "https://github.com/rsd"},
      {"description", fmt::format("exported by rsd from a {} dataset", env.empty() ? "rsd" : env)},
      {"rsd_metadata", rsd_metadata}};
  if (!GymId(env).empty()) {
    meta["env_spec"] = nlohmann::json({{"id", GymId(env)}, {"entry_point", "rsd:RsdEnv"}, {"reward_threshold", nullptr},
                                       {"nondeterministic", false}, {"max_episode_steps", nullptr}, {"order_enforce", true},
                                       {"disable_env_checker", false}, {"kwargs", {{"name", env}}},
                                       {"additional_wrappers", nlohmann::json::array()}, {"vector_entry_point", nullptr}})
                           .dump();
  }
  core::WriteFileAtomic(staging / "data" / "metadata.json", meta.dump(4) + "\n");
  if (dir.has_parent_path()) fs::create_directories(dir.parent_path());
  fs::rename(staging, dir);
}

}  // namespace rsd::data
