// A suite: the paper's comparison as one file — algorithms × tasks × data qualities × seeds, the
// training budget and one evaluation protocol — expanded into independent cells (one trained seed
// of one method on one dataset, evaluated). `rsd suite run` executes the cells, `rsd suite report`
// turns them into the paper's Tables 1-3. configs/suites/*.toml are the shipped suites; the format:
//
//   [suite]
//   seeds = [0, 1, 2, 3, 4]
//   [protocol]                       # the same for every method
//   episodes = 100
//   eval_seed = 1000
//   risks = ["cvar:0.1", "mean", "upper:0.1"]   # RS-Diffuser's sweep; the first is its table row
//   curve = [0.25, 0.5, 0.75]        # also evaluate the checkpoints nearest these budget fractions
//   calibration = true               # RS-Diffuser's critic against the returns that followed
//   guidance_scales = [0, 3, 30]     # RS-Diffuser's first risk again at these scales (diagnostic)
//   [tasks.pointmass]
//   env = "risky-pointmass"
//   qualities = ["buffer"]           # "buffer": CODAC's replay buffer; medium / expert / mixed: D4RL's
//   steps = 10000                    # gradient steps, the same for every method
//   seeds = [0, 1, 2]                # optional: this task's seeds instead of [suite] seeds
//   collect_set = ["sac.initial_alpha=0.1"]
//   [methods.cql]                    # a table row; `algo` defaults to the row's name
//   config = "configs/baselines/cql_{task}_cpu.toml"
//   [methods.rs-diffuser-rms]        # another inference of a row's trained models: trains nothing
//   models_from = "rs-diffuser"
//   eval_args = ["--guide-norm", "rms", "--scale", "0.1"]
//
// Every key is checked: an unknown one is an error that lists the keys the table takes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace rsd::suite {

// One task: an environment and the data qualities it is run on.
struct SuiteTask {
  std::string name;  // the key under [tasks]; also fills "{task}" in preset paths
  std::string env;
  std::vector<std::string> qualities;          // "buffer" or medium / expert / mixed
  int64_t steps = 0;                           // gradient steps for every method
  std::vector<int64_t> seeds;                  // training seeds; empty: the suite's
  std::string collect_config;                  // rsd collect --config ("" : none)
  std::vector<std::string> collect_set;        // rsd collect --set …
  std::map<std::string, std::string> data;     // quality → an existing dataset to use instead of collecting
};

// One row of the tables: an algorithm with its preset and settings.
struct SuiteMethod {
  std::string name;   // the key under [methods]
  std::string algo;   // rsd train --algo
  std::string label;  // how the tables name the row
  std::string config; // preset path; "{task}" is replaced by the task's name
  std::vector<std::string> train_set;  // extra rsd train --set
  std::vector<std::string> eval_args;  // extra rsd eval arguments
  std::map<std::string, int64_t> steps;  // task → steps, replacing the task's budget for this row
  // Rows that are not the paper's method as published: `extra` (a setting the paper does not have,
  // e.g. a ranking critic) or `privileged` (reads what a standard offline dataset does not hold,
  // e.g. redrawn penalties). Both are labelled rows; privileged rows never win a column.
  bool extra = false;
  bool privileged = false;
  // Another row whose trained models this row evaluates under its own eval_args (an inference-time
  // setting: RS-Diffuser's guidance step, scale, candidates). The row trains nothing: its preset,
  // train_set and steps are that row's, each cell waits for the same seed's cell of that row, and
  // the tables compare the two rows on the same models. "" : the row trains its own.
  std::string models_from;
};

struct SuiteProtocol {
  int episodes = 100;
  uint64_t eval_seed = 1000;
  std::vector<std::string> risks = {"cvar:0.1"};  // RS-Diffuser's; the first is its table row
  // Learning-curve points as fractions of the budget (e.g. 0.25, 0.5, 0.75): the saved checkpoint
  // nearest each is evaluated too (RS-Diffuser at its first risk), so a reader sees whether a method
  // was still improving. Reported beside the final checkpoint, never instead of it.
  std::vector<double> curve;
  // RS-Diffuser's guiding critic checked against what happened (`rsd eval --calibration` on the
  // final checkpoint): its predicted quantiles at every decision against the returns that
  // followed. The report's "Why" section reads it: the measurement issue #20 asks for when the
  // method trails a baseline. Evaluations stay the same; the check adds a little eval time.
  bool calibration = false;
  // Issue #20's guidance-scale diagnostic: RS-Diffuser's final checkpoint evaluated again at its
  // first risk under each of these scales w (0: unguided plans, the planner alone), with the
  // critic check when `calibration` is on, into eval/scale_<w>/. The report's "Guidance scale"
  // table sets them beside the preset's own scale; the table rows still use the preset's.
  std::vector<double> guidance_scales;
};

struct SuiteSpec {
  std::string description;
  std::vector<int64_t> seeds;
  SuiteProtocol protocol;
  std::vector<SuiteTask> tasks;      // in file order
  std::vector<SuiteMethod> methods;  // in file order
};

// One dataset the suite needs: collected once, shared by every method and seed (paired comparison).
struct SuiteDataset {
  std::string id;  // "<task>-<quality>"
  const SuiteTask* task = nullptr;
  std::string quality;
  std::filesystem::path path;  // where it is (given) or will be written
  bool given = false;          // an existing file named by the suite
};

// One cell: one method, one dataset, one seed.
struct SuiteCell {
  std::string id;  // "<task>-<quality>/<method>/s<seed>": also its folder under <out>/cells/
  const SuiteTask* task = nullptr;
  const SuiteMethod* method = nullptr;
  std::string quality;
  int64_t seed = 0;
  int64_t steps = 0;
  std::string dataset_id;
  std::filesystem::path config;  // the preset, "{task}" resolved
  // The cell whose trained models this one evaluates (SuiteMethod::models_from): its id; "" when
  // the cell trains its own.
  std::string models_cell_id;
};

SuiteSpec ParseSuite(const std::string& toml_text, const std::string& source_name);
SuiteSpec LoadSuite(const std::filesystem::path& path);

// The datasets of a suite whose results live under `out`: out/data/<task>-<quality>.h5 unless the
// suite names an existing file. Relative paths are relative to the working directory.
std::vector<SuiteDataset> SuiteDatasets(const SuiteSpec& spec, const std::filesystem::path& out);
std::vector<SuiteCell> SuiteCells(const SuiteSpec& spec);

// Which cells one `rsd suite run` works on (`--methods`, `--tasks`, `--qualities`, `--seeds`): empty
// lists select everything. The folder stays the whole suite's (its suite.toml, presets and report),
// so runs of different selections, here or on other machines, add up to one table.
struct CellSelection {
  std::vector<std::string> methods, tasks, qualities;
  std::vector<int64_t> seeds;
  bool All() const { return methods.empty() && tasks.empty() && qualities.empty() && seeds.empty(); }
};

// The suite's cells that `selection` names, in SuiteCells' order. A name the suite does not have is
// an error listing the names it has (a typo must not silently select nothing).
std::vector<SuiteCell> SelectCells(const SuiteSpec& spec, const CellSelection& selection);

// Where a cell's evaluation at guidance scale w goes, under its eval/: "scale_<w>" (w as %g), and
// the risk it is evaluated under: the protocol's first, or "none" at w = 0 (rsd refuses a guided
// risk at w = 0, which would label unguided plans with a risk).
std::string GuidanceScaleDir(double w);
std::string GuidanceScaleRisk(double w, const std::string& first_risk);

// "configs/baselines/cql_{task}_cpu.toml" with task "hopper" → "configs/baselines/cql_hopper_cpu.toml".
std::string ResolveTaskPattern(const std::string& pattern, const std::string& task);

// The saved checkpoint step nearest `fraction` × `steps` among `saved` (ascending), excluding the
// final one; -1 when there is none.
int64_t NearestCheckpoint(const std::vector<int64_t>& saved, double fraction, int64_t steps);

}  // namespace rsd::suite
