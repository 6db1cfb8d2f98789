#include "rsd/agents/behavior/quality_datasets.h"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdlib>
#include <unistd.h>

#include "rsd/core/atomic_file.h"
#include "rsd/core/error.h"
#include "rsd/core/rng.h"

namespace rsd::agents {

DataQuality ParseQuality(const std::string& name) {
  if (name == "medium") return DataQuality::kMedium;
  if (name == "expert") return DataQuality::kExpert;
  if (name == "mixed") return DataQuality::kMixed;
  RSD_FAIL("unknown data quality '{}'; use medium, expert or mixed", name);
}

std::string QualityName(DataQuality quality) {
  switch (quality) {
    case DataQuality::kMedium: return "medium";
    case DataQuality::kExpert: return "expert";
    case DataQuality::kMixed: return "mixed";
  }
  return "?";
}

SnapshotChoice ChooseSnapshots(const std::vector<PolicySnapshot>& snapshots, double medium_fraction) {
  RSD_CHECK(!snapshots.empty(),
            "no policy snapshots to choose medium/expert from: set collect.eval_every below collect.total_steps");
  SnapshotChoice choice;
  choice.expert = 0;
  for (int i = 1; i < static_cast<int>(snapshots.size()); ++i) {
    if (snapshots[i].eval_return > snapshots[choice.expert].eval_return) choice.expert = i;
  }
  const double target = medium_fraction * snapshots[choice.expert].eval_return;
  choice.medium = 0;
  for (int i = 1; i <= choice.expert; ++i) {
    if (std::abs(snapshots[i].eval_return - target) < std::abs(snapshots[choice.medium].eval_return - target)) {
      choice.medium = i;
    }
  }
  return choice;
}

void SaveBehaviorPolicy(const std::filesystem::path& dir, const std::string& env, const std::string& quality,
                        const PolicySnapshot& snapshot, const envs::EnvSpec& spec, int64_t hidden,
                        const std::string& command) {
  const std::filesystem::path folder = dir / env;
  std::filesystem::create_directories(folder);
  nlohmann::json meta = {{"env", env},
                         {"quality", quality},
                         {"obs_dim", spec.obs_dim},
                         {"act_dim", spec.act_dim},
                         {"act_low", spec.act_low},
                         {"act_high", spec.act_high},
                         {"sac_hidden", hidden},
                         {"eval_return", snapshot.eval_return},
                         {"train_step", snapshot.step},
                         {"command", command}};
  core::WriteFileAtomic(folder / (quality + ".pt"), snapshot.actor);
  core::WriteFileAtomic(folder / (quality + ".json"), meta.dump(2) + "\n");
}

BehaviorPolicy LoadBehaviorPolicy(const std::filesystem::path& pt_file) {
  std::filesystem::path json_file = pt_file;
  json_file.replace_extension(".json");
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(core::ReadFile(json_file));
  } catch (const nlohmann::json::exception& e) {
    RSD_FAIL("{} is not a behaviour-policy description: {}", json_file.string(), e.what());
  }
  BehaviorPolicy p;
  try {
    p.env = meta.at("env").get<std::string>();
    p.quality = meta.at("quality").get<std::string>();
    p.hidden = meta.at("sac_hidden").get<int64_t>();
    p.eval_return = meta.at("eval_return").get<double>();
    p.train_step = meta.at("train_step").get<int64_t>();
    SacOptions options;
    options.hidden = p.hidden;
    p.sac = std::make_unique<Sac>(meta.at("obs_dim").get<int>(), meta.at("act_dim").get<int>(),
                                  meta.at("act_low").get<double>(), meta.at("act_high").get<double>(), options, 0);
  } catch (const nlohmann::json::exception& e) {
    RSD_FAIL("{} lacks a field: {}", json_file.string(), e.what());
  }
  p.sac->LoadActor(core::ReadFile(pt_file));
  p.source = pt_file.string();
  return p;
}

std::filesystem::path FindShippedBehavior(const std::string& env, const std::string& quality) {
  // $RSD_DATA_DIR, when set, is the only place looked in: a user pointing at their own policies
  // never silently gets the shipped ones.
  std::vector<std::filesystem::path> roots;
  if (const char* dir = std::getenv("RSD_DATA_DIR"); dir != nullptr && *dir != '\0') {
    roots.emplace_back(dir);
  } else {
    char exe[4096];
    const ssize_t n = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
    if (n > 0) roots.push_back(std::filesystem::path(std::string(exe, n)).parent_path().parent_path() / "share/rsd");
    roots.emplace_back(RSD_SOURCE_DIR);
  }
  std::string searched;
  for (const auto& root : roots) {
    const std::filesystem::path file = root / "behavior" / env / (quality + ".pt");
    if (std::filesystem::is_regular_file(file)) return file;
    searched += "\n  " + file.string();
  }
  RSD_FAIL("no shipped {} behaviour policy for {}; looked in:{}\nTrain one with `rsd collect --env {} "
           "--quality {} --train-behavior` (set RSD_DATA_DIR to use policies kept elsewhere)",
           quality, env, searched, env, quality);
}

data::OfflineDataset RollOutPolicy(const std::string& env_name, core::Config& env_config, Sac& policy,
                                   int64_t transitions, uint64_t seed, std::vector<double>* episode_returns) {
  RSD_CHECK(transitions > 0, "collect.dataset_size must be positive, got {}", transitions);
  std::unique_ptr<envs::Env> env = envs::MakeEnv(env_name, env_config);
  data::OfflineDataset d;
  d.obs_dim = env->spec().obs_dim;
  d.act_dim = env->spec().act_dim;
  int64_t episode = 0;
  double episode_return = 0;
  std::vector<double> obs = env->Reset(core::DeriveSeed(seed, "rollout-episode", episode));
  for (int64_t step = 0; step < transitions; ++step) {
    const std::vector<double> action = policy.Act(obs, /*deterministic=*/false);
    const envs::StepResult r = env->Step(action);
    AppendTransition(d, obs, action, r, step + 1 == transitions);
    episode_return += r.reward;
    if (r.terminated || r.truncated) {
      if (episode_returns != nullptr) episode_returns->push_back(episode_return);
      episode_return = 0;
      obs = env->Reset(core::DeriveSeed(seed, "rollout-episode", ++episode));
    } else {
      obs = r.obs;
    }
  }
  d.metadata["env"] = env_name;
  d.metadata["env_config"] = env_config.ResolvedToml();
  d.metadata["act_low"] = fmt::format("{}", env->spec().act_low);
  d.metadata["act_high"] = fmt::format("{}", env->spec().act_high);
  d.metadata["seed"] = std::to_string(seed);
  d.metadata["rsd_version"] = RSD_VERSION_STRING;
  return d;
}

data::OfflineDataset FirstRows(const data::OfflineDataset& src, int64_t rows) {
  RSD_CHECK(rows > 0 && rows <= src.size(), "cannot keep {} of {} rows", rows, src.size());
  data::OfflineDataset d;
  d.obs_dim = src.obs_dim;
  d.act_dim = src.act_dim;
  d.observations.assign(src.observations.begin(), src.observations.begin() + rows * src.obs_dim);
  d.actions.assign(src.actions.begin(), src.actions.begin() + rows * src.act_dim);
  d.rewards.assign(src.rewards.begin(), src.rewards.begin() + rows);
  d.terminals.assign(src.terminals.begin(), src.terminals.begin() + rows);
  d.timeouts.assign(src.timeouts.begin(), src.timeouts.begin() + rows);
  if (src.has_next_observations()) {
    d.next_observations.assign(src.next_observations.begin(), src.next_observations.begin() + rows * src.obs_dim);
  }
  for (const auto& [name, column] : src.infos) d.infos[name].assign(column.begin(), column.begin() + rows);
  if (!d.terminals.back()) d.timeouts.back() = 1;
  d.metadata = src.metadata;
  return d;
}

}  // namespace rsd::agents
