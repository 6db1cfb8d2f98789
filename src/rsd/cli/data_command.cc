// `rsd data info FILE`: sizes, episodes, return statistics, penalties and violations of a dataset.
// `rsd data import d4rl FILE --relabel ROBOT --out OUT`: O-RAAC's penalties on a user's D4RL file.
// `rsd data import minari DIR --out OUT`: a Minari dataset in rsd's (D4RL) layout.
// `rsd data export minari RUN_OR_FILE DIR`: a dataset (or the one a run trained on) as a Minari folder.
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "rsd/cli/commands.h"
#include "rsd/core/atomic_file.h"
#include "rsd/core/error.h"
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

// A run directory's training data (its dataset.json names the file), or the file itself.
std::filesystem::path DatasetOf(const std::filesystem::path& source) {
  const std::filesystem::path record = source / "dataset.json";
  if (std::filesystem::is_directory(source) && std::filesystem::exists(record)) {
    const std::filesystem::path data = nlohmann::json::parse(core::ReadFile(record)).at("path").get<std::string>();
    // A relative path was relative to where `rsd train` ran, usually the run folder's parent.
    const std::filesystem::path beside = source.lexically_normal().parent_path() / data;
    if (std::filesystem::exists(data)) return data;
    RSD_CHECK(data.is_relative() && std::filesystem::exists(beside),
              "{} was trained on {}, which is not there (nor at {}); pass the dataset file instead", source.string(),
              data.string(), beside.string());
    return beside;
  }
  return source;
}

// "…/rsd/pointmass-v0" → "rsd/pointmass-v0": Minari finds a dataset by its path under
// $MINARI_DATASETS_PATH.
std::string DefaultDatasetId(const std::filesystem::path& dir) {
  const std::filesystem::path clean = dir.lexically_normal();
  const std::filesystem::path name = clean.filename().empty() ? clean.parent_path().filename() : clean.filename();
  const std::filesystem::path parent = clean.parent_path().filename();
  return parent.empty() ? name.string() : (parent / name).string();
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

  CLI::App* exporter = data->add_subcommand("export", "Write a dataset in another tool's format");
  exporter->require_subcommand(1);
  auto export_args = std::make_shared<ImportArgs>();
  auto dataset_id = std::make_shared<std::string>();
  CLI::App* to_minari = exporter->add_subcommand(
      "minari", "A dataset (or the one a run trained on) as a Minari folder that minari.load_dataset reads");
  to_minari->add_option("source", export_args->source, "dataset file, Minari folder or run directory")->required();
  to_minari->add_option("dir", export_args->out,
                        "new folder, e.g. $MINARI_DATASETS_PATH/rsd/pointmass-v0 (then minari.load_dataset("
                        "\"rsd/pointmass-v0\"))")
      ->required();
  to_minari->add_option("--dataset-id", *dataset_id, "Minari dataset id (default: the folder's last two names)");
  commands.Add(to_minari, [export_args, dataset_id] {
    const std::filesystem::path source = DatasetOf(export_args->source);
    const data::OfflineDataset d = data::LoadDataset(source);
    const std::string id = dataset_id->empty() ? DefaultDatasetId(export_args->out) : *dataset_id;
    data::SaveMinari(d, export_args->out, id);
    std::cout << fmt::format("{}: {} episodes, {} steps from {} as Minari dataset '{}'\n", export_args->out,
                             d.Episodes().size(), d.size(), source.string(), id);
  });
}

}  // namespace rsd::cli
