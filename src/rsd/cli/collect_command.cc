// `rsd collect`: generates an offline dataset with online SAC — CODAC's replay-buffer recipe
// (PointMass, Ant), or D4RL's medium / expert / mixed qualities (`--quality`, the locomotion robots)
// from shipped behaviour policies or a fresh SAC run (`--train-behavior`).
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <iostream>

#include "rsd/agents/behavior/collector.h"
#include "rsd/agents/behavior/quality_datasets.h"
#include "rsd/cli/commands.h"
#include "rsd/cli/portable_kernels.h"
#include "rsd/core/config.h"
#include "rsd/core/error.h"
#include "rsd/core/rng.h"
#include "rsd/data/dataset_io.h"
#include "rsd/data/dataset_summary.h"
#include "rsd/data/relabel.h"
#include "rsd/envs/env.h"
#include "rsd/risk/return_metrics.h"

namespace rsd::cli {
namespace {

struct CollectArgs {
  std::string env;
  std::string out;
  std::string config;
  std::string quality;
  std::string model_xml;
  std::string save_behavior;
  bool train_behavior = false;
  bool native_kernels = false;  // read by main() before parsing (portable_kernels.h)
  std::vector<std::string> sets;
};

void PrintLearningCurve(const agents::CollectStats& stats) {
  const size_t n = stats.episode_returns.size();
  if (n >= 20) {
    const std::vector<double> last(stats.episode_returns.end() - 20, stats.episode_returns.end());
    std::cout << fmt::format("behaviour SAC: mean return of its last 20 episodes {:.2f} (first 20: {:.2f}); {:.0f}s\n",
                             risk::Mean(last),
                             risk::Mean({stats.episode_returns.begin(), stats.episode_returns.begin() + 20}),
                             stats.seconds);
  }
}

void RecordBehaviourReturns(data::OfflineDataset& d, const std::vector<double>& returns) {
  if (returns.empty()) return;
  d.metadata["behavior_episodes"] = std::to_string(returns.size());
  d.metadata["behavior_return_mean"] = fmt::format("{:.4f}", risk::Mean(returns));
  d.metadata["behavior_return_cvar_0.1"] = fmt::format("{:.4f}", risk::EmpiricalCvar(returns, 0.1));
}

// The quality recipes. As D4RL's policies were, the behaviour SAC is trained on the plain task
// (penalties off, unless collect.train_with_penalties); the penalties enter the data: live in the
// medium/expert rollouts, and by O-RAAC's relabelling of the mixed replay buffer. Cheetah expert
// data uses O-RAAC's expert threshold (10) unless env.risk_threshold is set.
data::OfflineDataset CollectQuality(const CollectArgs& args, core::Config& config,
                                    const agents::CollectOptions& options) {
  const agents::DataQuality quality = agents::ParseQuality(args.quality);
  const std::string robot = args.env.rfind("risky-", 0) == 0 ? args.env.substr(6) : args.env;
  RSD_CHECK(robot == "halfcheetah" || robot == "hopper" || robot == "walker2d",
            "--quality (D4RL's recipe) is for risky-halfcheetah, risky-hopper and risky-walker2d; {} uses "
            "CODAC's replay-buffer recipe: leave --quality out",
            args.env);
  const bool train_with_penalties = config.GetBool("collect.train_with_penalties", false);
  const int64_t dataset_size = config.GetInt("collect.dataset_size", 100000);
  const double medium_fraction = config.GetDouble("collect.medium_fraction", 1.0 / 3.0);
  core::Config rollout_config = config;
  core::Config train_config = config;
  if (!train_with_penalties) train_config.Override("env.penalty_probability=0");
  if (quality == agents::DataQuality::kExpert && args.env == "risky-halfcheetah" && !config.Has("env.risk_threshold")) {
    rollout_config.Override("env.risk_threshold=10");
  }
  envs::MakeEnv(args.env, config);  // marks env.* used, so typos fail before training
  config.CheckAllUsed();
  std::unique_ptr<envs::Env> probe = envs::MakeEnv(args.env, rollout_config);

  agents::BehaviorPolicy policy;
  data::OfflineDataset buffer;
  if (args.train_behavior || quality == agents::DataQuality::kMixed) {
    agents::CollectOptions train = options;
    if (!args.train_behavior) {
      // mixed = the replay buffer up to medium: re-run the (seeded, deterministic) SAC up to the
      // shipped medium policy's step instead of the whole budget.
      const agents::BehaviorPolicy medium = agents::LoadBehaviorPolicy(agents::FindShippedBehavior(args.env, "medium"));
      train.total_steps = medium.train_step;
      std::cout << fmt::format("mixed: re-running SAC for {} steps (up to the shipped medium policy)\n",
                               train.total_steps);
    }
    RSD_CHECK(train.eval_every > 0, "--quality needs collect.eval_every > 0 to choose medium/expert snapshots");
    agents::CollectStats stats;
    buffer = agents::CollectReplayBuffer(args.env, train_config, train, &stats);
    PrintLearningCurve(stats);
    const agents::SnapshotChoice choice = agents::ChooseSnapshots(stats.snapshots, medium_fraction);
    const agents::PolicySnapshot& expert = stats.snapshots[choice.expert];
    const agents::PolicySnapshot& medium = args.train_behavior ? stats.snapshots[choice.medium] : stats.snapshots.back();
    if (!args.train_behavior) {
      // The re-run reproduces the shipped medium policy only under the preset it was trained with.
      const agents::BehaviorPolicy shipped = agents::LoadBehaviorPolicy(agents::FindShippedBehavior(args.env, "medium"));
      RSD_CHECK(medium.step == shipped.train_step && std::abs(medium.eval_return - shipped.eval_return) < 1e-6,
                "the SAC re-run did not reproduce the shipped medium policy (return {:.4f} at step {}, shipped "
                "{:.4f} at step {}): use the [collect]/[sac] preset it was trained with (see its .json), or "
                "--train-behavior",
                medium.eval_return, medium.step, shipped.eval_return, shipped.train_step);
    }
    std::cout << fmt::format("behaviour policies: expert = step {} (return {:.1f}), medium = step {} (return {:.1f})\n",
                             expert.step, expert.eval_return, medium.step, medium.eval_return);
    if (args.train_behavior) {
      const std::filesystem::path dir = args.save_behavior.empty()
                                            ? std::filesystem::path(args.out).parent_path() / "behavior"
                                            : std::filesystem::path(args.save_behavior);
      for (const auto& [name, snap] : {std::pair{"expert", &expert}, std::pair{"medium", &medium}}) {
        agents::SaveBehaviorPolicy(dir, args.env, name, *snap, probe->spec(), options.sac.hidden, CommandLine());
      }
      std::cout << fmt::format("behaviour policies written to {}/{}/\n", dir.string(), args.env);
    }
    if (quality == agents::DataQuality::kMixed) {
      data::OfflineDataset mixed = agents::FirstRows(buffer, medium.step);
      if (!train_with_penalties) mixed = data::RelabelOraac(mixed, robot, rollout_config, options.seed);
      mixed.metadata["behavior_policy"] = fmt::format(
          "sac replay buffer up to the medium snapshot (step {}, return {:.2f})", medium.step, medium.eval_return);
      return mixed;
    }
    policy.sac = std::make_unique<agents::Sac>(probe->spec().obs_dim, probe->spec().act_dim, probe->spec().act_low,
                                               probe->spec().act_high, options.sac, 0);
    const agents::PolicySnapshot& chosen = quality == agents::DataQuality::kExpert ? expert : medium;
    policy.sac->LoadActor(chosen.actor);
    policy.eval_return = chosen.eval_return;
    policy.train_step = chosen.step;
    policy.source = "this run's SAC";
  } else {
    policy = agents::LoadBehaviorPolicy(agents::FindShippedBehavior(args.env, args.quality));
    RSD_CHECK(policy.env == args.env, "{} was trained on {}, not {}", policy.source, policy.env, args.env);
    std::cout << fmt::format("behaviour policy: {} (step {}, return {:.1f})\n", policy.source, policy.train_step,
                             policy.eval_return);
  }
  std::vector<double> returns;
  data::OfflineDataset d = agents::RollOutPolicy(args.env, rollout_config, *policy.sac, dataset_size,
                                                 core::DeriveSeed(options.seed, "rollout"), &returns);
  d.metadata["behavior_policy"] = fmt::format("sac {} policy from {} (SAC step {}, deterministic return {:.2f})",
                                              args.quality, policy.source, policy.train_step, policy.eval_return);
  RecordBehaviourReturns(d, returns);
  return d;
}

void RunCollect(const CollectArgs& args) {
  core::Config config = args.config.empty() ? core::Config() : core::Config::FromFile(args.config);
  config.Override(args.sets);
  if (!args.model_xml.empty()) config.Override("env.model_xml=" + args.model_xml);
  const agents::CollectOptions options = agents::ReadCollectOptions(config);
  agents::CheckScriptedPathsTask(args.env, options.scripted);  // before any training
  data::OfflineDataset dataset;
  if (!args.quality.empty()) {
    dataset = CollectQuality(args, config, options);
    dataset.metadata["quality"] = args.quality;
  } else {
    // The environment reads env.* when it is built; build one now so typos fail before training.
    envs::MakeEnv(args.env, config);
    config.CheckAllUsed();
    agents::CollectStats stats;
    dataset = agents::CollectReplayBuffer(args.env, config, options, &stats);
    PrintLearningCurve(stats);
    if (options.scripted.episodes > 0) {
      const agents::ScriptedPathCounts counts = agents::AppendScriptedPaths(
          dataset, args.env, config, options.scripted, core::DeriveSeed(options.seed, "scripted"));
      std::cout << fmt::format("scripted: {} episodes, {} rows appended ({})\n", options.scripted.episodes,
                               counts.rows, dataset.metadata["scripted_recipe"]);
    }
  }
  dataset.metadata["collect_config"] = config.ResolvedToml();
  dataset.metadata["command"] = CommandLine();
  dataset.metadata["collect_kernels"] = CollectKernelsDescription();
  data::SaveD4rl(dataset, args.out);
  std::cout << data::FormatSummary(data::Summarize(dataset), args.out);
}

}  // namespace

void RegisterCollectCommand(CLI::App& app, CommandRegistry& commands) {
  auto args = std::make_shared<CollectArgs>();
  CLI::App* cmd = app.add_subcommand("collect", "Generate an offline dataset with online SAC (CODAC or D4RL recipe)");
  cmd->add_option("--env", args->env, "environment name (e.g. risky-pointmass, risky-hopper)")->required();
  cmd->add_option("--out", args->out, "output .h5 (D4RL layout)")->required();
  cmd->add_option("--config", args->config, "TOML with [collect], [sac] and [env] sections");
  cmd->add_option("--quality", args->quality,
                  "medium|expert|mixed (D4RL recipe); default: the whole replay buffer (CODAC recipe)")
      ->check(CLI::IsMember({"medium", "expert", "mixed"}));
  cmd->add_flag("--train-behavior", args->train_behavior,
                "train the behaviour SAC instead of rolling out the shipped medium/expert policy");
  cmd->add_option("--save-behavior", args->save_behavior,
                  "with --train-behavior: where to write the policies (default: behavior/ next to --out)");
  cmd->add_option("--model-xml", args->model_xml, "MJCF model with the robot's joint layout (MuJoCo envs)");
  cmd->add_option("--set", args->sets, "override section.key=value (repeatable)");
  cmd->add_flag("--native-kernels", args->native_kernels,
                "run the behaviour policy on this CPU's fastest kernels (the data then differs from other machines'; "
                "default: kernels every AVX2 CPU has, so the same command writes the same data everywhere)");
  commands.Add(cmd, [args] { RunCollect(*args); });
}

}  // namespace rsd::cli
