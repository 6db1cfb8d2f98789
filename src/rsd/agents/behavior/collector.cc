#include "rsd/agents/behavior/collector.h"

#include <spdlog/spdlog.h>

#include <chrono>

#include "rsd/core/error.h"
#include "rsd/core/log.h"
#include "rsd/core/rng.h"
#include "rsd/envs/env.h"
#include "rsd/nn/runtime.h"

namespace rsd::agents {

CollectOptions ReadCollectOptions(core::Config& c) {
  CollectOptions o;
  o.random_steps = c.GetInt("collect.random_steps", o.random_steps);
  o.total_steps = c.GetInt("collect.total_steps", o.total_steps);
  o.seed = static_cast<uint64_t>(c.GetInt("collect.seed", static_cast<int64_t>(o.seed)));
  o.threads = static_cast<int>(c.GetInt("collect.threads", o.threads));
  o.sac.hidden = c.GetInt("sac.hidden", o.sac.hidden);
  o.sac.lr = c.GetDouble("sac.lr", o.sac.lr);
  o.sac.gamma = c.GetDouble("sac.gamma", o.sac.gamma);
  o.sac.tau = c.GetDouble("sac.tau", o.sac.tau);
  o.sac.initial_alpha = c.GetDouble("sac.initial_alpha", o.sac.initial_alpha);
  o.sac.batch = c.GetInt("sac.batch", o.sac.batch);
  RSD_CHECK(o.total_steps > 0 && o.random_steps >= 0 && o.random_steps <= o.total_steps,
            "collect: need 0 ≤ random_steps ≤ total_steps and total_steps > 0, got {} and {}",
            o.random_steps, o.total_steps);
  return o;
}

data::OfflineDataset CollectReplayBuffer(const std::string& env_name, core::Config& env_config,
                                         const CollectOptions& options, CollectStats* stats) {
  nn::ConfigureRuntime(options.threads);
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<envs::Env> env = envs::MakeEnv(env_name, env_config);
  const envs::EnvSpec spec = env->spec();
  Sac sac(spec.obs_dim, spec.act_dim, spec.act_low, spec.act_high, options.sac,
          core::DeriveSeed(options.seed, "sac"));
  core::Rng action_rng(core::DeriveSeed(options.seed, "random-actions"));
  core::Rng batch_rng(core::DeriveSeed(options.seed, "replay"));

  ReplayBuffer buffer;
  buffer.obs_dim = spec.obs_dim;
  buffer.act_dim = spec.act_dim;
  data::OfflineDataset d;
  d.obs_dim = spec.obs_dim;
  d.act_dim = spec.act_dim;
  std::vector<float>& risky = d.infos["risky"];
  std::vector<float>& penalized = d.infos["penalized"];

  int64_t episode = 0;
  std::vector<double> obs = env->Reset(core::DeriveSeed(options.seed, "episode", episode));
  double episode_return = 0;
  std::vector<double> returns;
  core::ProgressLine progress("collect", options.total_steps);
  for (int64_t step = 0; step < options.total_steps; ++step) {
    std::vector<double> action(spec.act_dim);
    if (step < options.random_steps) {
      for (auto& a : action) a = action_rng.Uniform(spec.act_low, spec.act_high);
    } else {
      action = sac.Act(obs, false);
    }
    const envs::StepResult r = env->Step(action);
    buffer.Add(obs, action, r.reward, r.obs, r.terminated);
    // The dataset row: what was observed, done and received; a cut at the budget's end is a timeout.
    const bool last = step + 1 == options.total_steps;
    for (double v : obs) d.observations.push_back(static_cast<float>(v));
    for (double v : action) d.actions.push_back(static_cast<float>(v));
    for (double v : r.obs) d.next_observations.push_back(static_cast<float>(v));
    d.rewards.push_back(static_cast<float>(r.reward));
    d.terminals.push_back(r.terminated ? 1 : 0);
    d.timeouts.push_back(r.truncated || (last && !r.terminated) ? 1 : 0);
    risky.push_back(r.risky ? 1.0F : 0.0F);
    penalized.push_back(r.penalized ? 1.0F : 0.0F);
    episode_return += r.reward;

    if (step >= options.random_steps) sac.Update(buffer.Sample(options.sac.batch, batch_rng));
    if (r.terminated || r.truncated) {
      returns.push_back(episode_return);
      episode_return = 0;
      obs = env->Reset(core::DeriveSeed(options.seed, "episode", ++episode));
    } else {
      obs = r.obs;
    }
    if (step % 100 == 0) {
      progress.Update(step + 1, returns.empty() ? "" : fmt::format("last return {:.2f}", returns.back()));
    }
  }
  progress.Update(options.total_steps);
  progress.Finish();

  d.metadata["env"] = env_name;
  d.metadata["behavior_policy"] = "sac (risk-neutral), whole replay buffer (CODAC recipe)";
  d.metadata["seed"] = std::to_string(options.seed);
  d.metadata["random_steps"] = std::to_string(options.random_steps);
  d.metadata["total_steps"] = std::to_string(options.total_steps);
  d.metadata["act_low"] = fmt::format("{}", spec.act_low);
  d.metadata["act_high"] = fmt::format("{}", spec.act_high);
  d.metadata["env_config"] = env_config.ResolvedToml();
  d.metadata["rsd_version"] = RSD_VERSION_STRING;
  if (stats != nullptr) {
    stats->episode_returns = returns;
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return d;
}

}  // namespace rsd::agents
