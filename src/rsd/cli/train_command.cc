// `rsd train`: trains RS-Diffuser on a dataset, one model per seed, under one run directory.
#include <algorithm>
#include <spdlog/spdlog.h>

#include <iostream>
#include <thread>

#include "rsd/agents/baselines/registry.h"
#include "rsd/agents/checkpoint_layout.h"
#include "rsd/agents/offline/offline_trainer.h"
#include "rsd/agents/rs_diffuser/options.h"
#include "rsd/agents/rs_diffuser/trainer.h"
#include "rsd/cli/commands.h"
#include "rsd/agents/run_dir.h"
#include "rsd/core/config.h"
#include "rsd/core/error.h"
#include "rsd/core/atomic_file.h"
#include "rsd/data/dataset_io.h"
#include "rsd/data/dataset_summary.h"
#include "rsd/distributed/local_launcher.h"
#include "rsd/distributed/process_group.h"
#include "rsd/eval/report.h"
#include "rsd/nn/runtime.h"

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace rsd::cli {
namespace {

struct TrainArgs {
  std::string data;
  std::string config;
  std::string out;
  std::vector<std::string> sets;
  std::string seeds;
  bool resume = false;
  std::string algo;  // "" : the config's train.algo (default rs-diffuser)
  int nproc = 1;     // > 1: start that many local ranks (distributed/local_launcher.h)
  int jobs = 0;      // seeds trained side by side; 0: as many as the cores allow
  int cores = 0;     // hidden --cores: this process's share of the cores, given by the process that started it
  bool seed_worker = false;  // started by --jobs for one seed: the parent prepared the run directory
  distributed::DistributedOptions dist;  // this process's rank in a data-parallel job
};

// The command line without the given options (each with its value), for the processes a launcher starts.
std::vector<std::string> ArgumentsWithout(const std::vector<std::string>& options) {
  std::vector<std::string> out;
  const std::vector<std::string>& in = CommandArguments();
  for (size_t i = 0; i < in.size(); ++i) {
    bool dropped = false;
    for (const std::string& o : options) {
      if (in[i] == o) {
        ++i;  // and its value
        dropped = true;
      } else if (in[i].rfind(o + "=", 0) == 0) {
        dropped = true;
      }
    }
    if (!dropped) out.push_back(in[i]);
  }
  return out;
}

// The command line for `children` processes started side by side: without `drop` (each with its
// value), and with each child's equal share of this process's cores (--cores, which train.threads
// = 0 resolves to).
std::vector<std::string> ChildArguments(std::vector<std::string> drop, int children) {
  drop.push_back("--cores");
  std::vector<std::string> out = ArgumentsWithout(drop);
  out.insert(out.end(), {"--cores", std::to_string(std::max(1, nn::ProcessCores() / children))});
  return out;
}

// Seeds are independent: with more than one and more than one core, each trains in its own process
// (at most `jobs` at a time, by default as many as the cores hold at train.threads each), so a
// 5-seed run keeps both cores of a 2-core machine busy. Every seed's result is the one a
// sequential run gives, bit for bit. Returns false when the seeds should train here, in order.
bool TrainSeedsSideBySide(const TrainArgs& args, const std::vector<int64_t>& seeds, int threads) {
  if (args.seed_worker || args.dist.active() || seeds.size() < 2) return false;
  const int jobs = args.jobs > 0 ? args.jobs : DefaultJobs(std::max(1, threads));
  const int used = std::min<int>(jobs, static_cast<int>(seeds.size()));
  if (used < 2) return false;
  const fs::path logs = fs::path(args.out) / "logs";
  spdlog::info("training {} seeds, {} at a time in separate processes (--jobs {}); each one's output: {}/train_seed_S.log",
               seeds.size(), used, used, logs.string());
  distributed::RunSeedJobs(ChildArguments({"--seeds", "--jobs"}, used), seeds, used, logs,
                           [](const distributed::SeedJob& job) {
                             std::cout << (job.ok ? job.last_line : fmt::format("seed {} failed: {}", job.seed,
                                                                                 job.last_line))
                                       << std::endl;
                           });
  return true;
}

// What the run was trained on: path, size, behaviour statistics and provenance, for the report.
void WriteDatasetRecord(const fs::path& path, const std::string& source, const data::OfflineDataset& d) {
  const data::DatasetSummary s = data::Summarize(d);
  nlohmann::json j = {{"path", source},
                      {"transitions", s.transitions},
                      {"episodes", s.episodes},
                      {"return_mean", s.returns.mean},
                      {"return_median", s.returns.median},
                      {"return_cvar_0.1", s.returns.cvar},
                      {"penalties", s.penalties},
                      {"violations", s.violations},
                      {"episodes_with_penalties", s.episodes_with_penalties},
                      {"episodes_with_violations", s.episodes_with_violations},
                      {"metadata", s.metadata}};
  core::WriteFileAtomic(path, j.dump(2) + "\n");
}

// Refuses to overwrite a trained seed unless resuming. Every rank of a data-parallel job checks it,
// so that all of them stop at once, before the rendezvous.
void CheckSeedDirsFree(const TrainArgs& args, const std::vector<int64_t>& seeds) {
  for (int64_t seed : seeds) {
    const fs::path dir = agents::SeedDir(args.out, seed);
    RSD_CHECK(args.resume || !agents::HasCheckpoint(dir),
              "{} already holds a trained model; pass --resume to continue it or choose another --out",
              dir.string());
  }
}

// A resumed run continues the models it holds, whose shape and training law are in their model
// files: settings outside [train] and [plan] ([model], [diffusion], a baseline's [cql], …) that
// differ from the run's config.toml would be written into it while the models keep the old ones
// (session 36: a p = 1 quickstart run resumed with critic_time_power = 3 reported 3). [train] and
// [plan] may change (more steps, another scale).
void CheckResumeKeepsTheModel(const TrainArgs& args, const core::Config& config) {
  const fs::path saved = fs::path(args.out) / "config.toml";
  if (!args.resume || !fs::exists(saved)) return;
  const core::Config before = core::Config::FromFile(saved);
  const core::Config now = core::Config::FromString(config.ResolvedToml(), "the resolved settings");
  std::vector<std::string> changed;
  std::vector<std::string> sections = now.Sections();
  for (const std::string& s : before.Sections()) sections.push_back(s);
  std::sort(sections.begin(), sections.end());
  sections.erase(std::unique(sections.begin(), sections.end()), sections.end());
  for (const std::string& section : sections) {
    if (section == "train" || section == "plan") continue;
    const std::vector<std::string> a = before.Assignments(section), b = now.Assignments(section);
    for (const std::string& assignment : b) {
      if (std::find(a.begin(), a.end(), assignment) != a.end()) continue;
      const std::string key = assignment.substr(0, assignment.find('='));
      // A key the run's config.toml lacks predates it: the model files were read with its default.
      for (const std::string& old : a) {
        if (old.rfind(key + "=", 0) == 0) changed.push_back(fmt::format("{} (the run: {})", assignment, old.substr(key.size() + 1)));
      }
    }
  }
  RSD_CHECK(changed.empty(),
            "--resume continues the models in {} as they were trained, but this command changes their settings: {}; "
            "drop those --set / --config differences, or train into a new --out",
            args.out, fmt::join(changed, ", "));
}

// Checks the seed folders and records the run's config, command and data.
void PrepareRunDir(const TrainArgs& args, const std::vector<int64_t>& seeds, core::Config& config,
                   const data::OfflineDataset& dataset) {
  CheckSeedDirsFree(args, seeds);
  CheckResumeKeepsTheModel(args, config);
  const fs::path run(args.out);
  core::CreateDirectories(run);
  config.WriteResolved(run / "config.toml");
  eval::RecordCommand(run, CommandLine());
  WriteDatasetRecord(run / "dataset.json", args.data, dataset);
}

// Rank 0 of a job (or the only process) prepares the run folder; every other rank and every seed
// worker only checks that the seed folders are free, so that all of them stop at once.
void PrepareOrCheckRunDir(const TrainArgs& args, const std::vector<int64_t>& seeds, core::Config& config,
                          const data::OfflineDataset& dataset) {
  if (args.dist.rank == 0 && !args.seed_worker) {
    PrepareRunDir(args, seeds, config, dataset);
  } else {
    CheckSeedDirsFree(args, seeds);
  }
}

// The job's process group when this process is one rank of a data-parallel job, else null.
std::unique_ptr<distributed::ProcessGroup> JoinIfDistributed(const TrainArgs& args) {
  if (!args.dist.active()) return nullptr;
  spdlog::info("rank {} of {}: joining the job at {}:{}", args.dist.rank, args.dist.world_size, args.dist.master_addr,
               args.dist.master_port);
  return distributed::ProcessGroup::Join(args.dist);
}

void PrintCommunicationShare(int64_t seed, int world, double comm_seconds, double seconds) {
  std::cout << fmt::format("seed {}: {} processes; {:.1f}s of {:.1f}s in all-reduce and waiting ({:.1f}%)\n", seed,
                           world, comm_seconds, seconds, 100.0 * comm_seconds / std::max(seconds, 1e-9));
}

// CQL, CODAC, …: the shared offline trainer, one agent per seed.
void RunTrainBaseline(const TrainArgs& args, const std::string& algo, core::Config& config,
                      const data::OfflineDataset& dataset) {
  const bool writer = args.dist.rank == 0;
  agents::offline::OfflineTrainOptions options = agents::offline::ReadOfflineTrainOptions(config);
  // Build the agent once so that its options are read (and checked) before any work.
  agents::baselines::MakeBaseline(algo, agents::offline::DatasetAgentSpec(dataset), config, 0);
  config.CheckAllUsed();
  std::vector<int64_t> seeds = {static_cast<int64_t>(options.seed)};
  if (!args.seeds.empty()) seeds = agents::ParseSeedList(args.seeds);
  PrepareOrCheckRunDir(args, seeds, config, dataset);
  if (TrainSeedsSideBySide(args, seeds, options.threads)) return;
  const std::unique_ptr<distributed::ProcessGroup> group = JoinIfDistributed(args);
  for (int64_t seed : seeds) {
    options.seed = static_cast<uint64_t>(seed);
    const fs::path dir = agents::SeedDir(args.out, seed);
    const bool resume_this = args.resume && agents::HasCheckpoint(dir);
    spdlog::info("training {} seed {} on {} thread(s) → {}{}", algo, seed, nn::ResolveThreads(options.threads),
                 dir.string(), resume_this ? " (resuming)" : "");
    const agents::offline::OfflineTrainSummary s =
        agents::offline::TrainOffline(dataset, algo, config, options, dir, resume_this, group.get());
    if (!writer) continue;
    if (group) PrintCommunicationShare(seed, args.dist.world_size, s.comm_seconds, s.seconds);
    std::string losses;
    for (const auto& [name, value] : s.last_losses) losses += fmt::format("  {} {:.4g}", name, value);
    std::cout << fmt::format("seed {}: steps {}→{} in {:.1f}s{}  → {}\n", seed, s.first_step, s.last_step, s.seconds,
                             losses, dir.string());
  }
}

void RunTrain(const TrainArgs& args) {
  if (args.cores > 0) nn::SetProcessCores(args.cores);
  if (args.nproc > 1) {
    RSD_CHECK(!args.dist.active(), "--nproc starts its ranks itself; leave out --world-size and --rank");
    // The launcher passes each rank its own rendezvous flags (a free local port, this timeout).
    distributed::RunLocalWorkers(ChildArguments({"--nproc", "--dist-timeout", "--master-addr", "--master-port"},
                                                args.nproc),
                                 args.nproc, args.dist.timeout_s);
    return;
  }
  distributed::CheckDistributedOptions(args.dist);
  const bool writer = args.dist.rank == 0;  // rank 0 writes the run directory and reports
  if (!writer) spdlog::set_level(spdlog::level::warn);
  const fs::path run(args.out);
  const fs::path saved_config = run / "config.toml";
  core::Config config;
  if (!args.config.empty()) {
    config = core::Config::FromFile(args.config);
  } else if (args.resume && fs::exists(saved_config)) {
    config = core::Config::FromFile(saved_config);  // resume with the settings the run started with
  }
  // The data is read first: its recorded quality (medium, expert, mixed) selects the preset's
  // [quality.<q>] settings, which the --set overrides may still replace.
  const data::OfflineDataset dataset = data::LoadDataset(args.data);
  const auto recorded = dataset.metadata.find("quality");
  const std::string quality = recorded == dataset.metadata.end() ? "" : recorded->second;
  const bool preset_has_qualities = config.Has("quality");
  const std::vector<std::string> applied = config.ApplyVariant("quality", quality);
  if (!applied.empty()) {
    spdlog::info("preset settings for {} data: {}", quality, fmt::join(applied, " "));
  } else if (preset_has_qualities && quality.empty()) {
    spdlog::warn("{} records no quality (medium/expert/mixed); the preset's [quality.*] settings are not applied",
                 args.data);
  }
  config.Override(args.sets);
  if (!args.algo.empty()) config.Override("train.algo=" + args.algo);
  const std::string algo = config.GetString("train.algo", "rs-diffuser");
  if (algo != "rs-diffuser") {
    RunTrainBaseline(args, algo, config, dataset);
    return;
  }
  // A run saved before train.row_groups existed (session 26) computed every step as one group; a
  // resumed one keeps that arithmetic unless told otherwise, so its steps continue bit for bit.
  if (args.resume && fs::exists(saved_config) && !config.Has("train.row_groups") &&
      !core::Config::FromFile(saved_config).Has("train.row_groups")) {
    config.Override("train.row_groups=1");
    spdlog::info("{} predates train.row_groups: resuming with train.row_groups = 1, the arithmetic it was "
                 "trained with", saved_config.string());
  }
  agents::RsDiffuserOptions options = agents::ReadRsDiffuserOptions(config);
  config.CheckAllUsed();

  std::vector<int64_t> seeds = {static_cast<int64_t>(options.train.seed)};
  if (!args.seeds.empty()) seeds = agents::ParseSeedList(args.seeds);
  for (int64_t seed : seeds) {  // every check before the run folder is touched
    agents::CheckTrainingData(dataset, args.data, options, agents::SeedDir(run, seed), args.resume);
  }
  PrepareOrCheckRunDir(args, seeds, config, dataset);
  if (TrainSeedsSideBySide(args, seeds, options.train.threads)) return;
  const std::unique_ptr<distributed::ProcessGroup> group = JoinIfDistributed(args);

  for (int64_t seed : seeds) {
    options.train.seed = static_cast<uint64_t>(seed);
    const fs::path dir = agents::SeedDir(run, seed);
    const bool resume_this = args.resume && agents::HasCheckpoint(dir);
    spdlog::info("training seed {} on {} thread(s) → {}{}", seed, nn::ResolveThreads(options.train.threads),
                 dir.string(), resume_this ? " (resuming)" : "");
    const agents::TrainSummary s = agents::TrainRsDiffuser(dataset, options, dir, resume_this, group.get());
    if (!writer) continue;
    if (group) PrintCommunicationShare(seed, args.dist.world_size, s.comm_seconds, s.seconds);
    std::cout << fmt::format(
        "seed {}: steps {}→{} in {:.1f}s  planner {:.4f}  critic {:.4f}  invdyn {:.4f}{}  → {}\n", seed,
        s.first_step, s.last_step, s.seconds, s.planner_loss, s.critic_loss, s.invdyn_loss,
        options.model.ranking_critic == "none" ? std::string()
                                               : fmt::format("  ranking critic {:.4f}", s.ranking_critic_loss),
        dir.string());
  }
}

}  // namespace

void RegisterTrainCommand(CLI::App& app, CommandRegistry& commands) {
  auto args = std::make_shared<TrainArgs>();
  CLI::App* cmd = app.add_subcommand("train", "Train RS-Diffuser (planner, critic, inverse dynamics) or a baseline (--algo)");
  cmd->add_option("--data", args->data, "dataset: D4RL-layout .h5 or Minari folder")->required();
  cmd->add_option("--config", args->config, "TOML preset (configs/*.toml)");
  cmd->add_option("--out", args->out, "run directory, e.g. runs/pointmass")->required();
  cmd->add_option("--set", args->sets, "override a config value: section.key=value (repeatable)");
  cmd->add_option("--seeds", args->seeds, "train one model per seed, e.g. 0,1,2,3,4 (default: train.seed)");
  cmd->add_flag("--resume", args->resume, "continue from each seed's checkpoints/latest");
  cmd->add_option("--algo", args->algo, "rs-diffuser (default), cql, codac, oraac, owcpg, diffusion-ql or udac (sets train.algo)");
  // Data-parallel training (every algorithm): the flags a cluster launcher passes (docs/DISTRIBUTED.md).
  cmd->add_option("--nproc", args->nproc, "train with N processes on this machine (data-parallel)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--world-size", args->dist.world_size, "processes in a multi-machine job (with --rank)");
  cmd->add_option("--rank", args->dist.rank, "this process's rank, 0 … world-size − 1 (rank 0 writes the run)");
  cmd->add_option("--master-addr", args->dist.master_addr, "host of rank 0, where the job meets (default 127.0.0.1)");
  cmd->add_option("--master-port", args->dist.master_port, "port rank 0 listens on (default 29500)");
  cmd->add_option("--jobs", args->jobs,
                  "seeds trained side by side, each in its own process (default: as many as the cores hold at "
                  "train.threads each; 1: one after the other here)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--seed-worker", args->seed_worker, "")->group("");  // internal: one seed of --jobs
  // internal: this process's share of the cores (train.threads = 0 resolves to it), passed by --jobs,
  // --nproc and `rsd suite run` to the processes they start side by side
  cmd->add_option("--cores", args->cores, "")->group("")->check(CLI::PositiveNumber);
  cmd->add_option("--dist-timeout", args->dist.timeout_s,
                  "seconds a rank waits for the others (joining, each all-reduce) before it stops with an error "
                  "(default 300)");
  commands.Add(cmd, [args] { RunTrain(*args); });
}

}  // namespace rsd::cli
