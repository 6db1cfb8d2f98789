// `rsd data info FILE`: sizes, episodes, return statistics, penalties and violations of a dataset.
#include <iostream>

#include "rsd/cli/commands.h"
#include "rsd/data/dataset_io.h"
#include "rsd/data/dataset_summary.h"

namespace rsd::cli {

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
}

}  // namespace rsd::cli
