#include "rsd/agents/behavior/collector.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>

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
  o.eval_every = c.GetInt("collect.eval_every", o.eval_every);
  o.eval_episodes = static_cast<int>(c.GetInt("collect.eval_episodes", o.eval_episodes));
  // Read only when given, so a recipe without it records the same collect_config (and writes the
  // same file) as before the option existed.
  if (c.Has("collect.progress_shaping")) o.progress_shaping = c.GetDouble("collect.progress_shaping", 0.0);
  o.sac.hidden = c.GetInt("sac.hidden", o.sac.hidden);
  o.sac.lr = c.GetDouble("sac.lr", o.sac.lr);
  o.sac.gamma = c.GetDouble("sac.gamma", o.sac.gamma);
  o.sac.tau = c.GetDouble("sac.tau", o.sac.tau);
  o.sac.initial_alpha = c.GetDouble("sac.initial_alpha", o.sac.initial_alpha);
  if (c.Has("sac.target_entropy")) o.sac.target_entropy = c.GetDouble("sac.target_entropy", 0.0);
  o.sac.batch = c.GetInt("sac.batch", o.sac.batch);
  o.scripted = ReadScriptedPathOptions(c);
  RSD_CHECK(o.total_steps > 0, "collect.total_steps must be positive, got {}", o.total_steps);
  RSD_CHECK(o.random_steps >= 0 && o.random_steps <= o.total_steps,
            "collect.random_steps must lie in [0, collect.total_steps = {}], got {}", o.total_steps, o.random_steps);
  RSD_CHECK(o.progress_shaping >= 0, "collect.progress_shaping must be ≥ 0 (0: no shaping), got {}",
            o.progress_shaping);
  return o;
}

void AppendTransition(data::OfflineDataset& d, const std::vector<double>& obs, const std::vector<double>& action,
                      const envs::StepResult& r, bool cut) {
  for (double v : obs) d.observations.push_back(static_cast<float>(v));
  for (double v : action) d.actions.push_back(static_cast<float>(v));
  for (double v : r.obs) d.next_observations.push_back(static_cast<float>(v));
  d.rewards.push_back(static_cast<float>(r.reward));
  d.terminals.push_back(r.terminated ? 1 : 0);
  d.timeouts.push_back(r.truncated || (cut && !r.terminated) ? 1 : 0);
  d.infos["risky"].push_back(r.risky ? 1.0F : 0.0F);
  d.infos["penalized"].push_back(r.penalized ? 1.0F : 0.0F);
  d.infos["penalty_shift"].push_back(static_cast<float>(r.penalty_shift));
}

namespace {

// The shaping potential φ(s) = −k·‖goal − xy‖ of CollectOptions::progress_shaping.
double ProgressPotential(const envs::Env& env, double k) {
  const std::vector<double> xy = env.Position(), goal = env.Goal();
  return -k * std::hypot(goal[0] - xy[0], goal[1] - xy[1]);
}

}  // namespace

double EvaluatePolicy(Sac& sac, envs::Env& env, int episodes, uint64_t seed, int* goals_reached) {
  double total = 0;
  if (goals_reached != nullptr) *goals_reached = 0;
  for (int e = 0; e < episodes; ++e) {
    std::vector<double> obs = env.Reset(core::DeriveSeed(seed, "eval-episode", e));
    while (true) {
      const envs::StepResult r = env.Step(sac.Act(obs, true));
      total += r.reward;
      if (r.reached_goal && goals_reached != nullptr) ++*goals_reached;
      if (r.terminated || r.truncated) break;
      obs = r.obs;
    }
  }
  return total / episodes;
}

data::OfflineDataset CollectReplayBuffer(const std::string& env_name, core::Config& env_config,
                                         const CollectOptions& options, CollectStats* stats) {
  nn::ConfigureRuntime(options.threads);
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<envs::Env> env = envs::MakeEnv(env_name, env_config);
  const bool shaping = options.progress_shaping > 0;
  RSD_CHECK(!shaping || (env->Goal().size() == 2 && env->Position().size() == 2),
            "collect.progress_shaping = {} needs a task with a goal; {} has none: set it to 0",
            options.progress_shaping, env_name);
  std::unique_ptr<envs::Env> eval_env = options.eval_every > 0 ? envs::MakeEnv(env_name, env_config) : nullptr;
  std::vector<PolicySnapshot> snapshots;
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
    const double potential = shaping ? ProgressPotential(*env, options.progress_shaping) : 0.0;
    const envs::StepResult r = env->Step(action);
    double learned_reward = r.reward;
    if (shaping) {
      const double next_potential = r.terminated ? 0.0 : ProgressPotential(*env, options.progress_shaping);
      learned_reward += options.sac.gamma * next_potential - potential;
    }
    buffer.Add(obs, action, learned_reward, r.obs, r.terminated);
    AppendTransition(d, obs, action, r, step + 1 == options.total_steps);
    episode_return += r.reward;

    if (step >= options.random_steps) sac.Update(buffer.Sample(options.sac.batch, batch_rng));
    if (r.terminated || r.truncated) {
      returns.push_back(episode_return);
      episode_return = 0;
      obs = env->Reset(core::DeriveSeed(options.seed, "episode", ++episode));
    } else {
      obs = r.obs;
    }
    if (options.eval_every > 0 && (step + 1) % options.eval_every == 0) {
      PolicySnapshot snap;
      snap.step = step + 1;
      int goals = 0;
      snap.eval_return = EvaluatePolicy(sac, *eval_env, options.eval_episodes,
                                        core::DeriveSeed(options.seed, "eval", snapshots.size()), &goals);
      snap.actor = sac.SaveActor();
      spdlog::info("step {}: deterministic policy returns {:.1f} (mean of {} episodes, {} at the goal)", snap.step,
                   snap.eval_return, options.eval_episodes, goals);
      snapshots.push_back(std::move(snap));
    }
    if (step % 100 == 0) {
      progress.Update(step + 1, returns.empty() ? "" : fmt::format("last return {:.2f}, α {:.3g}", returns.back(), sac.alpha()));
    }
  }
  progress.Update(options.total_steps);
  progress.Finish();

  d.metadata["env"] = env_name;
  d.metadata["behavior_policy"] = "sac (risk-neutral), whole replay buffer (CODAC recipe)";
  d.metadata["seed"] = std::to_string(options.seed);
  d.metadata["random_steps"] = std::to_string(options.random_steps);
  d.metadata["total_steps"] = std::to_string(options.total_steps);
  if (shaping) {
    d.metadata["behavior_policy"] += fmt::format(
        ", trained on progress-shaped rewards (k = {}; the rows hold the environment's)", options.progress_shaping);
  }
  d.metadata["act_low"] = fmt::format("{}", spec.act_low);
  d.metadata["act_high"] = fmt::format("{}", spec.act_high);
  d.metadata["env_config"] = env_config.ResolvedToml();
  d.metadata["rsd_version"] = RSD_VERSION_STRING;
  if (stats != nullptr) {
    stats->episode_returns = returns;
    stats->snapshots = std::move(snapshots);
    stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return d;
}

}  // namespace rsd::agents
