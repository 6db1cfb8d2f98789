// `rsd suite run FILE --out DIR`, `rsd suite report DIR` and `rsd suite export FROM TO`: the
// paper's comparison from one file (rsd/suite/: the format, the runner, the tables, the records).
#include <fmt/format.h>

#include <iostream>

#include "rsd/cli/commands.h"
#include "rsd/core/error.h"
#include "rsd/suite/suite_export.h"
#include "rsd/suite/suite_report.h"
#include "rsd/suite/suite_runner.h"

namespace fs = std::filesystem;

namespace rsd::cli {
namespace {

struct SuiteArgs {
  std::string file;
  std::string out;
  int jobs = 2;
  std::string rsd;
  bool dry_run = false;
  double progress_seconds = 60;
  suite::CellSelection selection;
};

// What a run would do, without doing it: every dataset and cell with its state.
void PrintPlan(const SuiteArgs& args) {
  const suite::SuiteSpec spec = suite::LoadSuite(args.file);
  for (const suite::SuiteDataset& d : suite::SuiteDatasets(spec, args.out)) {
    std::cout << fmt::format("dataset {:<24} {:<8} {}\n", d.id, fs::exists(d.path) ? "ready" : "collect", d.path.string());
  }
  for (const suite::SuiteCell& c : suite::SelectCells(spec, args.selection)) {
    const fs::path dir = suite::CellDir(args.out, c);
    const char* state = suite::CellFinished(args.out, c)  ? "done"
                        : fs::exists(dir / "train.json") ? "eval"
                        : fs::exists(dir)                ? "resume"
                                                         : "train";
    std::cout << fmt::format("cell {:<40} {:<7} {} steps, {}\n", c.id, state, c.steps, c.config.string());
  }
}

void RunSuiteCommand(const SuiteArgs& args) {
  if (args.dry_run) {
    PrintPlan(args);
    return;
  }
  suite::SuiteRunOptions options;
  options.suite_file = args.file;
  options.out = args.out;
  options.jobs = args.jobs;
  options.rsd_binary = args.rsd;
  options.progress_seconds = args.progress_seconds;
  options.selection = args.selection;
  const suite::SuiteRunSummary summary = suite::RunSuite(options);
  const suite::SuiteReportFiles files = suite::WriteSuiteReport(args.out);
  std::cout << "tables: " << files.markdown.string() << "\n";
  RSD_CHECK(summary.failed == 0, "{} of {} cells failed (their logs are listed above); fix the cause and run the same "
            "command again: finished cells are kept", summary.failed, summary.cells);
}

}  // namespace

void RegisterSuiteCommands(CLI::App& app, CommandRegistry& commands) {
  CLI::App* suite = app.add_subcommand("suite", "Run the paper's comparison from a suite file, and tabulate it");
  suite->require_subcommand(1);

  auto args = std::make_shared<SuiteArgs>();
  CLI::App* run = suite->add_subcommand(
      "run", "Create the datasets, train and evaluate every cell (skips finished ones, resumes half-finished ones)");
  run->add_option("file", args->file, "suite file (configs/suites/*.toml)")->required();
  run->add_option("--out", args->out, "results folder, e.g. results/paper_cpu")->required();
  run->add_option("--jobs", args->jobs, "single-threaded jobs at once (default 2)")->default_val(2)->check(AtLeastOne());
  run->add_option("--rsd", args->rsd, "the rsd program the jobs run (default: this one)");
  run->add_option("--progress-every", args->progress_seconds, "seconds between progress lines (default 60)")
      ->default_val(60)
      ->check(CLI::PositiveNumber);
  run->add_flag("--dry-run", args->dry_run, "list the datasets and cells and what each still needs; run nothing");
  // A part of the suite into the same folder: the rest stays for another run (or machine), and the
  // report always covers the whole suite.
  run->add_option("--methods", args->selection.methods, "only these rows (e.g. cql,codac; default: all)")
      ->delimiter(',');
  run->add_option("--tasks", args->selection.tasks, "only these tasks (default: all)")->delimiter(',');
  run->add_option("--qualities", args->selection.qualities, "only these data qualities (default: all)")
      ->delimiter(',');
  run->add_option("--seeds", args->selection.seeds, "only these seeds (e.g. 2,3; default: all)")->delimiter(',');
  commands.Add(run, [args] { RunSuiteCommand(*args); });

  auto out = std::make_shared<std::string>();
  CLI::App* report = suite->add_subcommand("report", "Write tables.md (+ .json, .csv, plots) from a results folder");
  report->add_option("dir", *out, "results folder that `rsd suite run` wrote")->required();
  commands.Add(report, [out] {
    const suite::SuiteReportFiles files = suite::WriteSuiteReport(*out);
    std::cout << fmt::format("{} of {} cells finished\ntables: {}\n       {}\n       {}\n", files.cells_found,
                             files.cells_total, files.markdown.string(), files.json.string(), files.csv.string());
    for (const auto& p : files.plots) std::cout << "plot:  " << p.string() << "\n";
  });

  auto from = std::make_shared<std::string>(), to = std::make_shared<std::string>();
  CLI::App* exp = suite->add_subcommand(
      "export", "Copy a results folder's finished cells without their weights (JSON records, presets) into another "
                "folder, merging, and tabulate there: what to commit beside a table, or continue from elsewhere");
  exp->add_option("from", *from, "results folder that `rsd suite run` or `rsd suite export` wrote")->required();
  exp->add_option("to", *to, "folder to copy into (created; cells already finished there are kept)")->required();
  commands.Add(exp, [from, to] {
    const suite::SuiteExportSummary s = suite::ExportSuite(*from, *to);
    std::cout << fmt::format("{} cells copied, {} already there (kept; {} of them gained records, e.g. a calibration), "
                             "{} not finished in {}\n{} of {} cells finished in {}\ntables: {}\n",
                             s.copied, s.kept, s.updated, s.unfinished, *from, s.report.cells_found,
                             s.report.cells_total, *to, s.report.markdown.string());
  });
}

}  // namespace rsd::cli
