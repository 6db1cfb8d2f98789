// `rsd data info FILE`: sizes, episodes, return statistics, penalties and violations of a dataset.
// `rsd data import d4rl FILE --relabel ROBOT --out OUT`: O-RAAC's penalties on a user's D4RL file.
// `rsd data import minari DIR --out OUT`: a Minari dataset in rsd's (D4RL) layout.
#include <iostream>

#include "rsd/cli/commands.h"
#include "rsd/data/dataset_io.h"
#include "rsd/data/dataset_summary.h"
#include "rsd/data/relabel.h"

namespace rsd::cli {
namespace {

struct ImportArgs {
  std::string source;
  std::string out;
  std::string relabel;
  uint64_t seed = 0;
  std::vector<std::string> sets;
};

void Finish(data::OfflineDataset& d, const std::string& source, const std::string& out) {
  d.metadata["imported_from"] = source;
  d.metadata["command"] = CommandLine();
  data::SaveD4rl(d, out);
  std::cout << data::FormatSummary(data::Summarize(d), out);
}

}  // namespace

void RegisterDataCommands(CLI::App& app, CommandRegistry& commands) {
  CLI::App* data = app.add_subcommand("data", "Inspect and convert offline datasets");
  data->require_subcommand(1);

  CLI::App* info = data->add_subcommand(
      "info", "Print sizes, episodes, return statistics, penalties and violations of a dataset");
  auto path = std::make_shared<std::string>();
  info->add_option("file", *path, "D4RL-layout .h5/.hdf5 file or Minari dataset folder")->required();
  commands.Add(info, [path] {
    const data::OfflineDataset dataset = data::LoadDataset(*path);
    std::cout << data::FormatSummary(data::Summarize(dataset), *path);
  });

  CLI::App* import = data->add_subcommand("import", "Convert a D4RL or Minari dataset to rsd's layout");
  import->require_subcommand(1);
  auto d4rl_args = std::make_shared<ImportArgs>();
  CLI::App* d4rl = import->add_subcommand("d4rl", "Apply O-RAAC's stochastic penalties to a D4RL MuJoCo file");
  d4rl->add_option("file", d4rl_args->source, "D4RL .hdf5 (e.g. hopper-medium-v2.hdf5)")->required();
  d4rl->add_option("--relabel", d4rl_args->relabel, "halfcheetah|hopper|walker2d")
      ->required()
      ->check(CLI::IsMember({"halfcheetah", "hopper", "walker2d"}));
  d4rl->add_option("--out", d4rl_args->out, "output .h5")->required();
  d4rl->add_option("--seed", d4rl_args->seed, "seed of the penalty draws")->default_val(0);
  d4rl->add_option("--set", d4rl_args->sets,
                   "penalty setting env.key=value, e.g. env.risk_threshold=10 for cheetah expert data");
  commands.Add(d4rl, [d4rl_args] {
    core::Config config;
    config.Override(d4rl_args->sets);
    data::OfflineDataset d = data::RelabelOraac(data::LoadD4rl(d4rl_args->source), d4rl_args->relabel, config,
                                                d4rl_args->seed);
    config.CheckAllUsed();
    Finish(d, d4rl_args->source, d4rl_args->out);
  });

  auto minari_args = std::make_shared<ImportArgs>();
  CLI::App* minari = import->add_subcommand("minari", "Read a Minari dataset folder and write rsd's layout");
  minari->add_option("dir", minari_args->source, "Minari dataset folder (holding data/main_data.hdf5)")->required();
  minari->add_option("--out", minari_args->out, "output .h5")->required();
  commands.Add(minari, [minari_args] {
    data::OfflineDataset d = data::LoadMinari(minari_args->source);
    Finish(d, minari_args->source, minari_args->out);
  });
}

}  // namespace rsd::cli
