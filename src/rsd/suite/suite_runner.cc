#include "rsd/suite/suite_runner.h"

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "rsd/agents/checkpoint_layout.h"
#include "rsd/core/atomic_file.h"
#include "rsd/core/child_process.h"
#include "rsd/core/error.h"
#include "rsd/core/machine.h"
#include "rsd/eval/report.h"
#include "rsd/suite/suite_lock.h"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace rsd::suite {
namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
void OnStopSignal(int signal) { g_stop_signal = signal; }

fs::path SelfExecutable() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  RSD_CHECK(!ec, "cannot find the rsd executable (/proc/self/exe): {}; pass --rsd PATH", ec.message());
  return self;
}

std::string Quoted(const std::vector<std::string>& argv) {
  std::string line;
  for (const std::string& a : argv) {
    if (!line.empty()) line += ' ';
    line += a.find_first_of(" \"'") == std::string::npos ? a : "'" + a + "'";
  }
  return line;
}

// What one child process is doing.
// kCalibrate: a finished RS-Diffuser cell's final evaluation again with `--calibration`, for a
// cell that finished before the suite asked for the check (the evaluation repeats bit for bit).
// kScales: a finished RS-Diffuser cell's first risk at the protocol's other guidance scales.
enum class Stage { kCollect, kTrain, kEval, kCalibrate, kScales };
const char* StageName(Stage s) {
  switch (s) {
    case Stage::kCollect: return "collect";
    case Stage::kTrain: return "train";
    case Stage::kEval: return "eval";
    case Stage::kCalibrate: return "calibrate";
    case Stage::kScales: return "scales";
  }
  return "?";
}

struct Job {
  Stage stage;
  size_t index;  // into datasets (collect) or cells (train, eval)
  pid_t pid;
  Clock::time_point started;
  fs::path log;
  std::vector<std::vector<std::string>> next;  // commands of the same stage still to run, in order
  double cpu_s = 0;                            // of the commands already finished
  // Training: the checkpoint step this run resumed from (0: from scratch). A resumed cell's
  // wall and CPU seconds are this run's only: the killed run's are gone with it.
  int64_t resumed_from_step = 0;
};

// Starts `argv` (argv[0] = the program) with stdout and stderr appended to `log`, single-threaded,
// dying with its parent.
pid_t Spawn(const std::vector<std::string>& argv, const fs::path& log) {
  core::CreateDirectories(log.parent_path());
  {
    std::ofstream header(log, std::ios::app);
    header << "$ " << Quoted(argv) << "\n";
  }
  // One thread per job: the runner's parallelism is across jobs (set for BLAS and OpenMP too).
  return core::SpawnChild(argv.front(), argv, {log, /*append=*/true, /*single_thread=*/true}, argv.front());
}

std::string Duration(double seconds) {
  const int64_t s = static_cast<int64_t>(seconds + 0.5);
  if (s >= 3600) return fmt::format("{}h{:02d}m", s / 3600, (s % 3600) / 60);
  if (s >= 60) return fmt::format("{}m{:02d}s", s / 60, s % 60);
  return fmt::format("{}s", s);
}

class Runner {
 public:
  Runner(const SuiteRunOptions& options, const SuiteSpec& spec)
      : options_(options),
        spec_(spec),
        datasets_(SuiteDatasets(spec, options.out)),
        cells_(SelectCells(spec, options.selection)),
        all_cells_(SuiteCells(spec)),
        rsd_(options.rsd_binary.empty() ? SelfExecutable() : options.rsd_binary),
        cpu_(core::CpuModel()) {}

  SuiteRunSummary Run() {
    CheckInputs();
    FreezePresets();
    SuiteRunSummary summary;
    summary.cells = static_cast<int>(cells_.size());
    for (const SuiteCell& c : cells_) {
      if (CellFinished(options_.out, c)) ++summary.finished_before;
    }
    const std::string selected =
        options_.selection.All() ? "" : fmt::format(" selected of {}", SuiteCells(spec_).size());
    std::cout << fmt::format("suite {}: {} datasets, {} cells{} ({} methods), {} finished; {} jobs at a time\n",
                             options_.suite_file.string(), datasets_.size(), cells_.size(), selected,
                             spec_.methods.size(), summary.finished_before, options_.jobs);
    std::cout.flush();
    start_ = Clock::now();
    Clock::time_point last_progress = start_;
    while (true) {
      if (g_stop_signal != 0) {
        StopAll();
        RSD_CHECK(false, "stopped by signal {}: {} of {} cells finished; run the same command again to continue "
                  "(finished cells are kept, half-trained ones resume)", static_cast<int>(g_stop_signal),
                  CountFinished(), cells_.size());
      }
      const bool finished = ReapFinished();
      while (static_cast<int>(running_.size()) < options_.jobs) {
        if (!StartNext()) break;
      }
      if (running_.empty()) break;
      if (finished) {
        PrintProgress();
        last_progress = Clock::now();
      } else if (std::chrono::duration<double>(Clock::now() - last_progress).count() >= options_.progress_seconds) {
        PrintProgress();
        last_progress = Clock::now();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    summary.finished_now = CountFinished() - summary.finished_before;
    summary.failed = static_cast<int>(failed_cells_.size());
    std::cout << fmt::format("suite finished: {} of {} cells done ({} this run), {} failed, {} wall\n",
                             CountFinished(), cells_.size(), summary.finished_now, summary.failed,
                             Duration(std::chrono::duration<double>(Clock::now() - start_).count()));
    for (const auto& [index, log] : failed_cells_) {
      std::cout << fmt::format("  failed: {} (log: {})\n", cells_[index].id, log.string());
    }
    for (const auto& [index, log] : failed_datasets_) {
      std::cout << fmt::format("  failed: dataset {} (log: {})\n", datasets_[index].id, log.string());
    }
    return summary;
  }

 private:
  // Everything a cell needs is checked before any process starts.
  void CheckInputs() const {
    for (const SuiteDataset& d : datasets_) {
      RSD_CHECK(!d.given || fs::exists(d.path), "suite task {}: data file {} (quality {}) does not exist",
                d.task->name, d.path.string(), d.quality);
      RSD_CHECK(d.task->collect_config.empty() || fs::exists(d.task->collect_config),
                "suite task {}: collect_config {} does not exist", d.task->name, d.task->collect_config);
    }
    for (const SuiteCell& c : SuiteCells(spec_)) {  // every cell's, as FreezePresets reads them all
      RSD_CHECK(fs::exists(c.config), "suite method {} on task {}: preset {} does not exist (from config = \"{}\")",
                c.method->name, c.task->name, c.config.string(), c.method->config);
    }
    RSD_CHECK(fs::exists(rsd_), "the rsd program {} does not exist", rsd_.string());
    // A row evaluating another row's models needs them trained here or trained by this run.
    for (const SuiteCell& c : cells_) {
      if (c.models_cell_id.empty() || CellFinished(options_.out, c)) continue;
      const fs::path models = ModelsDir(options_.out, c);
      const bool selected = CellIndex(c.models_cell_id) < cells_.size();
      RSD_CHECK(selected || fs::exists(models / "train.json"),
                "suite cell {} evaluates the models of {} (models_from = \"{}\"), which are not trained yet; select "
                "that row too (--methods {},{}) or run it first",
                c.id, c.models_cell_id, c.method->models_from, c.method->models_from, c.method->name);
      RSD_CHECK(!fs::exists(models / "train.json") || agents::HasCheckpoint(models / fmt::format("seed_{}", c.seed)),
                "suite cell {} evaluates the models of {}, but that cell keeps no weights (an exported or restored "
                "cell has none); train it again here (delete {}) or leave row {} out",
                c.id, c.models_cell_id, models.string(), c.method->name);
    }
  }

  size_t CellIndex(const std::string& id) const {
    for (size_t i = 0; i < cells_.size(); ++i) {
      if (cells_[i].id == id) return i;
    }
    return cells_.size();
  }

  // The presets are read once, when a results folder is first run: each is copied to
  // <out>/presets/<its path>, and every cell trains (every dataset is collected) from the copy, so
  // a preset edited during a run, or between a run and its restart, cannot give the cells after it
  // other settings than the cells before. (Session 22: presets edited under a running suite made
  // its next 9 cells fail.) A preset that no longer matches its copy is reported; a new results
  // folder picks up the edit.
  void FreezePresets() {
    // Every cell's, selected or not: a later run of the other cells uses the presets of this one.
    for (const SuiteCell& c : SuiteCells(spec_)) Freeze(c.config);
    for (const SuiteDataset& d : datasets_) {
      if (!d.task->collect_config.empty()) Freeze(d.task->collect_config);
    }
  }

  void Freeze(const fs::path& source) {
    if (frozen_.count(source) != 0) return;
    fs::path relative;  // the preset's own path under <out>/presets, with no way out of it
    for (const fs::path& part : source.relative_path()) relative /= part == ".." ? fs::path("up") : part;
    const fs::path copy = options_.out / "presets" / relative;
    const std::string text = core::ReadFile(source);
    if (!fs::exists(copy)) {
      core::CreateDirectories(copy.parent_path());
      core::WriteFileAtomic(copy, text);
    } else if (core::ReadFile(copy) != text) {
      std::cout << fmt::format("note: {} changed since this suite first ran; its cells keep the copy taken then, "
                               "{} (a new --out folder uses the edited preset)\n",
                               source.string(), copy.string());
    }
    frozen_[source] = copy;
  }

  const fs::path& FrozenPreset(const fs::path& source) const { return frozen_.at(source); }

  const SuiteDataset& DatasetOf(const SuiteCell& c) const {
    for (const SuiteDataset& d : datasets_) {
      if (d.id == c.dataset_id) return d;
    }
    RSD_CHECK(false, "cell {} has no dataset (this is a bug in rsd)", c.id);
  }
  size_t DatasetIndex(const std::string& id) const {
    for (size_t i = 0; i < datasets_.size(); ++i) {
      if (datasets_[i].id == id) return i;
    }
    return datasets_.size();
  }

  bool IsRunning(Stage stage, size_t index) const {
    for (const Job& j : running_) {
      if (j.index == index && (j.stage == stage || (stage != Stage::kCollect && j.stage != Stage::kCollect))) return true;
    }
    return false;
  }

  int CountFinished() const {
    int n = 0;
    for (const SuiteCell& c : cells_) n += CellFinished(options_.out, c) ? 1 : 0;
    return n;
  }

  // Starts the next job that can run now: a dataset a waiting cell needs, else a cell's next stage.
  bool StartNext() {
    for (size_t i = 0; i < cells_.size(); ++i) {
      const SuiteCell& c = cells_[i];
      if (failed_cells_.count(i) || IsRunning(Stage::kTrain, i)) continue;
      const fs::path dir = CellDir(options_.out, c);
      if (CellFinished(options_.out, c)) {
        if (NeedsCalibration(c)) {
          Start(Stage::kCalibrate, i, {FinalEval(c)}, dir / "eval.log");
          return true;
        }
        std::vector<std::vector<std::string>> scales = ScaleEvals(c);
        if (scales.empty()) continue;
        Start(Stage::kScales, i, std::move(scales), dir / "eval.log");
        return true;
      }
      const size_t d = DatasetIndex(c.dataset_id);
      if (failed_datasets_.count(d)) {
        failed_cells_[i] = failed_datasets_[d];
        continue;
      }
      if (!fs::exists(datasets_[d].path)) {
        if (IsRunning(Stage::kCollect, d)) continue;  // wait for it
        StartCollect(d);
        return true;
      }
      if (!fs::exists(dir / "train.json")) {
        if (!c.models_cell_id.empty()) {
          // Another row's models: wait for them (CheckInputs made sure they are trained here or by
          // this run), and fail with them.
          const size_t source = CellIndex(c.models_cell_id);
          if (source < cells_.size() && failed_cells_.count(source)) {
            failed_cells_[i] = failed_cells_[source];
            continue;
          }
          if (!fs::exists(ModelsDir(options_.out, c) / "train.json")) continue;
          ShareModels(c);
          StartEval(i);
        } else {
          StartTrain(i);
        }
      } else {
        StartEval(i);
      }
      return true;
    }
    return false;
  }

  // Starts the first of `commands`; the others run one after another as the same job.
  void Start(Stage stage, size_t index, std::vector<std::vector<std::string>> commands, const fs::path& log) {
    const std::vector<std::string> first = commands.front();
    commands.erase(commands.begin());
    running_.push_back(Job{stage, index, Spawn(first, log), Clock::now(), log, std::move(commands), 0.0});
  }

  void StartCollect(size_t d) {
    const SuiteDataset& data = datasets_[d];
    std::vector<std::string> argv = {rsd_.string(), "collect", "--env", data.task->env, "--out", data.path.string()};
    if (data.quality != "buffer") argv.insert(argv.end(), {"--quality", data.quality});
    if (!data.task->collect_config.empty()) {
      argv.insert(argv.end(), {"--config", FrozenPreset(data.task->collect_config).string()});
    }
    for (const std::string& s : data.task->collect_set) argv.insert(argv.end(), {"--set", s});
    Start(Stage::kCollect, d, {argv}, fs::path(data.path.string() + ".log"));
  }

  void StartTrain(size_t i) {
    const SuiteCell& c = cells_[i];
    const fs::path dir = CellDir(options_.out, c);
    std::vector<std::string> argv = {rsd_.string(), "train",          "--algo", c.method->algo,
                                     "--data",      DatasetOf(c).path.string(), "--config", FrozenPreset(c.config).string(),
                                     "--out",       dir.string(),     "--seeds", std::to_string(c.seed),
                                     "--set",       fmt::format("train.steps={}", c.steps),
                                     "--cores",     "1"};  // single-threaded: the cells are the suite's parallelism
    for (const std::string& s : c.method->train_set) argv.insert(argv.end(), {"--set", s});
    // A half-trained seed continues from its last checkpoint, bit for bit.
    const fs::path seed_dir = dir / fmt::format("seed_{}", c.seed);
    int64_t resumed_from = 0;
    if (agents::HasCheckpoint(seed_dir)) {
      argv.push_back("--resume");
      const std::vector<int64_t> saved = agents::CheckpointSteps(seed_dir);
      resumed_from = saved.empty() ? 0 : saved.back();
    }
    Start(Stage::kTrain, i, {argv}, dir / "train.log");
    running_.back().resumed_from_step = resumed_from;
  }

  // A models_from cell's training record: no training of its own, the models named.
  void ShareModels(const SuiteCell& c) {
    const nlohmann::json train = {{"models_from", c.models_cell_id}, {"wall_s", 0.0}, {"cpu_s", 0.0},
                                  {"resumed_from_step", 0}};
    core::WriteFileAtomic(CellDir(options_.out, c) / "train.json", train.dump(2) + "\n");
    std::cout << fmt::format("shared: {} evaluates the models of {}\n", c.id, c.models_cell_id);
  }

  // `rsd eval` of a cell's models under the protocol's episodes and seed, single-threaded.
  std::vector<std::string> EvalCommand(const SuiteCell& c) const {
    return {rsd_.string(), "eval", "--run", ModelsDir(options_.out, c).string(), "--env", c.task->env,
            "--episodes", std::to_string(spec_.protocol.episodes), "--eval-seed",
            std::to_string(spec_.protocol.eval_seed),
            "--jobs", "1", "--threads", "1"};  // the cells are the suite's parallelism
  }

  // The final checkpoint under the protocol's risks (and the critic's calibration when asked).
  std::vector<std::string> FinalEval(const SuiteCell& c) const {
    std::vector<std::string> final_eval = EvalCommand(c);
    if (c.method->algo == "rs-diffuser") {
      std::string risks;
      for (const std::string& r : spec_.protocol.risks) risks += (risks.empty() ? "" : ",") + r;
      final_eval.insert(final_eval.end(), {"--risk", risks, "--no-reference"});
      if (spec_.protocol.calibration) final_eval.push_back("--calibration");
    }
    final_eval.insert(final_eval.end(), c.method->eval_args.begin(), c.method->eval_args.end());
    // Another row's models: this row's figures go to its own cell, the models' run is not touched.
    if (!c.models_cell_id.empty()) final_eval.insert(final_eval.end(), {"--out", (CellDir(options_.out, c) / "eval").string()});
    return final_eval;
  }

  // A finished RS-Diffuser cell without the calibration the suite asks for, whose weights are
  // still here (an exported cell has none: it keeps its tables, without the check).
  bool NeedsCalibration(const SuiteCell& c) const {
    if (!spec_.protocol.calibration || c.method->algo != "rs-diffuser") return false;
    const fs::path dir = CellDir(options_.out, c);
    return !fs::exists(dir / "eval" / "calibration" / (eval::RiskFileStem(spec_.protocol.risks.front()) + ".json")) &&
           agents::HasCheckpoint(ModelsDir(options_.out, c) / fmt::format("seed_{}", c.seed));
  }

  // The evaluations a finished RS-Diffuser cell still lacks of `[protocol] guidance_scales`: its
  // final checkpoint at the first risk and each scale w, into eval/scale_<w>/ (with the critic
  // check when the suite asks for it). None for a baseline, or once the weights are gone.
  std::vector<std::vector<std::string>> ScaleEvals(const SuiteCell& c) const {
    std::vector<std::vector<std::string>> commands;
    if (c.method->algo != "rs-diffuser" || spec_.protocol.guidance_scales.empty()) return commands;
    // A row that sets its own scale (e.g. with another guidance step) is not on the protocol's scale line.
    const std::vector<std::string>& own = c.method->eval_args;
    if (std::find(own.begin(), own.end(), "--scale") != own.end()) return commands;
    const fs::path dir = CellDir(options_.out, c);
    if (!agents::HasCheckpoint(ModelsDir(options_.out, c) / fmt::format("seed_{}", c.seed))) return commands;
    for (double w : spec_.protocol.guidance_scales) {
      const std::string risk = GuidanceScaleRisk(w, spec_.protocol.risks.front());
      const fs::path out = dir / "eval" / GuidanceScaleDir(w);
      if (fs::exists(out / (eval::RiskFileStem(risk) + ".json"))) continue;
      std::vector<std::string> argv = EvalCommand(c);
      argv.insert(argv.end(), {"--risk", risk});
      if (w != 0) argv.insert(argv.end(), {"--scale", fmt::format("{:g}", w)});
      if (spec_.protocol.calibration) argv.push_back("--calibration");
      argv.insert(argv.end(), c.method->eval_args.begin(), c.method->eval_args.end());
      argv.insert(argv.end(), {"--out", out.string()});
      commands.push_back(argv);
    }
    return commands;
  }

  // The final checkpoint, then the learning-curve checkpoints.
  void StartEval(size_t i) {
    const SuiteCell& c = cells_[i];
    const fs::path dir = CellDir(options_.out, c);
    const std::vector<std::string> base = EvalCommand(c);
    std::vector<std::vector<std::string>> commands = {FinalEval(c)};
    // Learning curves are of a row's own training; a models_from row has none.
    const std::vector<int64_t> saved = c.models_cell_id.empty() ? agents::CheckpointSteps(dir / fmt::format("seed_{}", c.seed))
                                                                : std::vector<int64_t>{};
    std::vector<int64_t> curve_steps;
    for (double f : spec_.protocol.curve) {
      const int64_t step = NearestCheckpoint(saved, f, c.steps);
      if (step < 0 || std::find(curve_steps.begin(), curve_steps.end(), step) != curve_steps.end()) continue;
      curve_steps.push_back(step);
      std::vector<std::string> curve = base;
      if (c.method->algo == "rs-diffuser") curve.insert(curve.end(), {"--risk", spec_.protocol.risks.front()});
      curve.insert(curve.end(), c.method->eval_args.begin(), c.method->eval_args.end());
      curve.insert(curve.end(), {"--checkpoint", std::to_string(step)});
      commands.push_back(curve);
    }
    Start(Stage::kEval, i, commands, dir / "eval.log");
  }

  // Collects every finished child; true when one finished.
  bool ReapFinished() {
    bool any = false;
    for (size_t k = 0; k < running_.size();) {
      int status = 0;
      rusage usage{};
      const pid_t done = wait4(running_[k].pid, &status, WNOHANG, &usage);
      if (done == 0) {
        ++k;
        continue;
      }
      const double cpu = static_cast<double>(usage.ru_utime.tv_sec) + 1e-6 * static_cast<double>(usage.ru_utime.tv_usec);
      const bool ok = done == running_[k].pid && WIFEXITED(status) && WEXITSTATUS(status) == 0;
      if (ok && !running_[k].next.empty() && g_stop_signal == 0) {  // the stage's next command
        Job& job = running_[k];
        job.cpu_s += cpu;
        job.pid = Spawn(job.next.front(), job.log);
        job.next.erase(job.next.begin());
        ++k;
        continue;
      }
      const Job job = running_[k];
      running_.erase(running_.begin() + static_cast<long>(k));
      any = true;
      const double wall = std::chrono::duration<double>(Clock::now() - job.started).count();
      Finished(job, ok, wall, job.cpu_s + cpu, status);
    }
    return any;
  }

  void Finished(const Job& job, bool ok, double wall, double cpu, int status) {
    const std::string what = job.stage == Stage::kCollect ? "dataset " + datasets_[job.index].id : cells_[job.index].id;
    if (!ok) {
      const std::string how = WIFSIGNALED(status) ? fmt::format("killed by signal {}", WTERMSIG(status))
                                                  : fmt::format("exit {}", WEXITSTATUS(status));
      std::cout << fmt::format("failed: {} {} ({}): {}\n  log: {}\n", StageName(job.stage), what, how,
                               core::LastLogLine(job.log), job.log.string());
      if (g_stop_signal != 0) return;  // stopped by the user: resumable, not a failure
      if (job.stage == Stage::kCollect) {
        failed_datasets_[job.index] = job.log;
      } else {
        failed_cells_[job.index] = job.log;
      }
      return;
    }
    std::cout << fmt::format("done: {} {} in {} ({} CPU)\n", StageName(job.stage), what, Duration(wall), Duration(cpu));
    if (job.stage == Stage::kCollect) return;
    const SuiteCell& c = cells_[job.index];
    const fs::path dir = CellDir(options_.out, c);
    const nlohmann::json stage = {{"wall_s", wall}, {"cpu_s", cpu}, {"log", job.log.filename().string()}};
    if (job.stage == Stage::kCalibrate || job.stage == Stage::kScales) {
      // The cell's record gains the diagnostic's cost, nothing else changes.
      nlohmann::json cell = nlohmann::json::parse(core::ReadFile(dir / "cell.json"));
      cell[job.stage == Stage::kCalibrate ? "calibration" : "guidance_scales"] = stage;
      core::WriteFileAtomic(dir / "cell.json", cell.dump(2) + "\n");
      return;
    }
    if (job.stage == Stage::kTrain) {
      nlohmann::json train = stage;
      train["resumed_from_step"] = job.resumed_from_step;
      core::WriteFileAtomic(dir / "train.json", train.dump(2) + "\n");
      return;
    }
    const nlohmann::json train = nlohmann::json::parse(core::ReadFile(dir / "train.json"));
    const nlohmann::json cell = {{"id", c.id},
                                 {"method", c.method->name},
                                 {"algo", c.method->algo},
                                 {"label", c.method->label},
                                 {"extra", c.method->extra},
                                 {"privileged", c.method->privileged},
                                 {"task", c.task->name},
                                 {"env", c.task->env},
                                 {"quality", c.quality},
                                 {"seed", c.seed},
                                 {"steps", c.steps},
                                 {"preset", c.config.string()},
                                 {"preset_copy", FrozenPreset(c.config).string()},
                                 {"train_set", c.method->train_set},
                                 {"eval_args", c.method->eval_args},
                                 {"dataset", DatasetOf(c).path.string()},
                                 {"train", train},
                                 {"models_from", c.models_cell_id},
                                 {"eval", stage},
                                 {"cpu", cpu_},
                                 {"jobs", options_.jobs}};
    core::WriteFileAtomic(dir / "cell.json", cell.dump(2) + "\n");
  }

  // Estimated wall seconds of a cell from finished ones: the same method and task first, then the
  // same method scaled by steps, then any cell scaled by steps; empty before any cell finished.
  // Every finished cell of the suite counts, selected or not: a selection's first progress line
  // already knows what an earlier run's cells cost.
  std::optional<double> Estimate(const SuiteCell& c) const {
    double same = 0, method = 0, any = 0;
    int n_same = 0, n_method = 0, n_any = 0;
    for (const SuiteCell& other : all_cells_) {
      const fs::path file = CellDir(options_.out, other) / "cell.json";
      if (!fs::exists(file)) continue;
      const nlohmann::json j = nlohmann::json::parse(core::ReadFile(file));
      const double wall = j.at("train").at("wall_s").get<double>() + j.at("eval").at("wall_s").get<double>();
      const double per_step = wall / static_cast<double>(std::max<int64_t>(1, other.steps));
      if (other.method == c.method && other.task == c.task) {
        same += wall;
        ++n_same;
      }
      if (other.method == c.method) {
        method += per_step;
        ++n_method;
      }
      any += per_step;
      ++n_any;
    }
    const double steps = static_cast<double>(c.steps);
    if (n_same > 0) return same / n_same;
    if (n_method > 0) return method / n_method * steps;
    if (n_any > 0) return any / n_any * steps;
    return std::nullopt;
  }

  void PrintProgress() const {
    int finished = 0, waiting = 0;
    double left = 0;
    bool known = true;
    for (size_t i = 0; i < cells_.size(); ++i) {
      if (CellFinished(options_.out, cells_[i])) {
        ++finished;
        continue;
      }
      if (failed_cells_.count(i)) continue;
      ++waiting;
      const std::optional<double> e = Estimate(cells_[i]);
      if (e) {
        left += *e;
      } else {
        known = false;
      }
    }
    std::string running;
    for (const Job& j : running_) {
      const double age = std::chrono::duration<double>(Clock::now() - j.started).count();
      const std::string what = j.stage == Stage::kCollect ? datasets_[j.index].id : cells_[j.index].id;
      running += fmt::format("{}{} {} {}", running.empty() ? "" : ", ", StageName(j.stage), what, Duration(age));
      // A check is not in the cells' estimates.
      if (j.stage != Stage::kCalibrate && j.stage != Stage::kScales) left -= std::min(age, left);
    }
    const std::string eta = known ? "≈ " + Duration(left / std::max(1, options_.jobs)) : "after the first cell";
    // Running cells are among the waiting ones; a collection or a diagnostic of a finished cell is not.
    const int cells_running = static_cast<int>(std::count_if(running_.begin(), running_.end(), [](const Job& j) {
      return j.stage == Stage::kTrain || j.stage == Stage::kEval;
    }));
    std::cout << fmt::format("[{}] cells: {} done, {} running, {} left ({} failed); ETA {} | {}\n",
                             Duration(std::chrono::duration<double>(Clock::now() - start_).count()), finished,
                             cells_running, waiting - cells_running, failed_cells_.size(), eta,
                             running.empty() ? "idle" : running);
    std::cout.flush();
  }

  void StopAll() {
    for (const Job& j : running_) kill(j.pid, SIGTERM);
    for (const Job& j : running_) {
      int status = 0;
      waitpid(j.pid, &status, 0);
    }
    running_.clear();
  }

  const SuiteRunOptions& options_;
  const SuiteSpec& spec_;
  std::vector<SuiteDataset> datasets_;
  std::vector<SuiteCell> cells_;      // the selected cells, which this run trains
  std::vector<SuiteCell> all_cells_;  // every cell of the suite (cost estimates)
  fs::path rsd_;
  std::string cpu_;
  std::vector<Job> running_;
  std::map<size_t, fs::path> failed_cells_, failed_datasets_;
  std::map<fs::path, fs::path> frozen_;  // preset → its copy under <out>/presets
  Clock::time_point start_;
};

}  // namespace

fs::path CellDir(const fs::path& out, const SuiteCell& cell) { return out / "cells" / cell.id; }
fs::path ModelsDir(const fs::path& out, const SuiteCell& cell) {
  return cell.models_cell_id.empty() ? CellDir(out, cell) : out / "cells" / cell.models_cell_id;
}
bool CellFinished(const fs::path& out, const SuiteCell& cell) { return fs::exists(CellDir(out, cell) / "cell.json"); }

SuiteRunSummary RunSuite(const SuiteRunOptions& options) {
  RSD_CHECK(options.jobs >= 1, "--jobs must be at least 1, got {}", options.jobs);
  const SuiteSpec spec = LoadSuite(options.suite_file);
  Runner runner(options, spec);  // selects the cells: a bad selection is refused before the folder is made
  SuiteLock lock(options.out);
  // The suite as run, so that `rsd suite report` knows the rows and tasks without the original file.
  core::WriteFileAtomic(options.out / "suite.toml", core::ReadFile(options.suite_file));
  g_stop_signal = 0;
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  struct sigaction old_int {}, old_term {};
  sigaction(SIGINT, &action, &old_int);
  sigaction(SIGTERM, &action, &old_term);
  try {
    const SuiteRunSummary summary = runner.Run();
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
    return summary;
  } catch (...) {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
    throw;
  }
}

}  // namespace rsd::suite
