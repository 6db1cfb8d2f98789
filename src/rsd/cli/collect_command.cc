// `rsd collect`: generates an offline dataset by online risk-neutral SAC (CODAC's recipe).
#include <fmt/format.h>

#include <iostream>

#include "rsd/agents/behavior/collector.h"
#include "rsd/cli/commands.h"
#include "rsd/core/config.h"
#include "rsd/data/dataset_io.h"
#include "rsd/envs/env.h"
#include "rsd/data/dataset_summary.h"
#include "rsd/risk/return_metrics.h"

namespace rsd::cli {
namespace {

struct CollectArgs {
  std::string env;
  std::string out;
  std::string config;
  std::vector<std::string> sets;
};

void RunCollect(const CollectArgs& args) {
  core::Config config = args.config.empty() ? core::Config() : core::Config::FromFile(args.config);
  config.Override(args.sets);
  const agents::CollectOptions options = agents::ReadCollectOptions(config);
  // The environment reads env.* when it is built; build one now so typos fail before training.
  envs::MakeEnv(args.env, config);
  config.CheckAllUsed();
  agents::CollectStats stats;
  data::OfflineDataset dataset = agents::CollectReplayBuffer(args.env, config, options, &stats);
  dataset.metadata["collect_config"] = config.ResolvedToml();
  data::SaveD4rl(dataset, args.out);
  std::cout << data::FormatSummary(data::Summarize(dataset), args.out);
  const size_t n = stats.episode_returns.size();
  if (n >= 20) {
    const std::vector<double> last(stats.episode_returns.end() - 20, stats.episode_returns.end());
    std::cout << fmt::format("behaviour SAC: mean return of its last 20 episodes {:.2f} (first 20: {:.2f}); {:.0f}s\n",
                             risk::Mean(last),
                             risk::Mean({stats.episode_returns.begin(), stats.episode_returns.begin() + 20}),
                             stats.seconds);
  }
}

}  // namespace

void RegisterCollectCommand(CLI::App& app, CommandRegistry& commands) {
  auto args = std::make_shared<CollectArgs>();
  CLI::App* cmd = app.add_subcommand("collect", "Generate an offline dataset with online SAC (CODAC recipe)");
  cmd->add_option("--env", args->env, "environment name (e.g. risky-pointmass)")->required();
  cmd->add_option("--out", args->out, "output .h5 (D4RL layout)")->required();
  cmd->add_option("--config", args->config, "TOML with [collect], [sac] and [env] sections");
  cmd->add_option("--set", args->sets, "override section.key=value (repeatable)");
  commands.Add(cmd, [args] { RunCollect(*args); });
}

}  // namespace rsd::cli
