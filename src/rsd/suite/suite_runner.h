// `rsd suite run`: executes a suite's datasets and cells as independent `rsd collect`, `rsd train`
// and `rsd eval` processes, at most `jobs` at a time, each single-threaded.
//
// Restartable by construction: a dataset exists once `rsd collect` has written it (atomically); a
// cell's training is finished when <cell>/train.json exists and its evaluation when cell.json does.
// A rerun skips what is finished, resumes a half-trained seed from its last checkpoint (bit-exact,
// as `rsd train --resume`) and re-evaluates a half-evaluated one. A lock file keeps two runners
// off the same results folder; every child dies with the runner (PR_SET_PDEATHSIG), so a killed
// runner leaves no process writing behind it.
//
// Layout under `out`:
//   suite.toml                 the suite file as last run
//   data/<task>-<quality>.h5   the datasets (+ .log: rsd collect's output)
//   cells/<task>-<quality>/<method>/s<seed>/   one run directory per cell (rsd train --out),
//                              with train.log, eval.log, train.json and cell.json
#pragma once

#include <filesystem>
#include <string>

#include "rsd/suite/suite_spec.h"

namespace rsd::suite {

struct SuiteRunOptions {
  std::filesystem::path suite_file;
  std::filesystem::path out;
  int jobs = 2;
  std::filesystem::path rsd_binary;  // the program to run; default: this process's own executable
  double progress_seconds = 60;      // a progress line at least this often
  CellSelection selection;           // the cells to work on (default: all)
};

struct SuiteRunSummary {
  int cells = 0, finished_before = 0, finished_now = 0, failed = 0;
};

// Runs every unfinished dataset and cell; returns counts. Failed cells do not stop the others;
// the summary counts them and names their logs.
SuiteRunSummary RunSuite(const SuiteRunOptions& options);

// The run directory of a cell, and whether the cell is finished (its cell.json exists).
std::filesystem::path CellDir(const std::filesystem::path& out, const SuiteCell& cell);
// Where a cell's trained models are: its own directory, or for a models_from row the same seed's
// cell of the row it names.
std::filesystem::path ModelsDir(const std::filesystem::path& out, const SuiteCell& cell);
bool CellFinished(const std::filesystem::path& out, const SuiteCell& cell);

}  // namespace rsd::suite
