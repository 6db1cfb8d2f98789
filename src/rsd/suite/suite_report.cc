#include "rsd/suite/suite_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "rsd/core/atomic_file.h"
#include "rsd/core/error.h"
#include "rsd/eval/paper_tables.h"
#include "rsd/eval/plots.h"
#include "rsd/eval/report.h"
#include "rsd/risk/return_metrics.h"
#include "rsd/suite/suite_runner.h"
#include "rsd/suite/suite_spec.h"

namespace fs = std::filesystem;

namespace rsd::suite {
namespace {

using eval::IsNavigation;

// The metrics the tables show, as eval/<risk>.json names them per seed.
const std::vector<std::string> kMetrics = {"mean", "median", "cvar_0.1", "violations", "penalties", "goal_reached",
                                           "fell"};

// One guidance scale of RS-Diffuser's first protocol risk (`[protocol] guidance_scales`): the
// seeds evaluated there, their metrics and, with the critic check, the first decision's
// predicted and realised CVaR_0.1.
struct ScalePoint {
  std::vector<int64_t> seeds;
  std::map<std::string, std::vector<double>> values;  // metric → one value per seed
  std::vector<double> first_predicted, first_realised;
};

// Adds one seed's first-decision CVaR_0.1, predicted and realised, from its calibration record.
void AddFirstDecision(const nlohmann::json& per_seed, ScalePoint& point) {
  const nlohmann::json& first = per_seed.at("first_decision");
  point.first_predicted.push_back(first.at("predicted_cvar").get<double>());
  point.first_realised.push_back(first.at("realised_cvar").get<double>());
}

// One row of a table: a method (at one risk) on one dataset, with its seeds' values.
struct Row {
  std::string dataset;  // "<task>-<quality>"
  const SuiteTask* task = nullptr;
  std::string quality;
  const SuiteMethod* method = nullptr;
  std::string risk;
  std::vector<int64_t> seeds;
  std::map<std::string, std::vector<double>> values;  // metric → one value per seed
  // Training cost of the cells trained in one run; a resumed cell's record holds only its last
  // run's seconds, so it is listed in train_resumed_seeds and left out of these.
  std::vector<double> train_cpu_s, train_wall_s, eval_wall_s;
  std::vector<int64_t> train_resumed_seeds;
  std::vector<int64_t> steps;
  std::string blas_kernel, cpu;
  nlohmann::json options = nlohmann::json::array();
  // Learning curve: per protocol curve point, the values of the checkpoint nearest it, per seed.
  std::map<size_t, std::map<std::string, std::vector<double>>> curve;
  // RS-Diffuser's critic calibration (eval/calibration/<risk>.json, `[protocol] calibration`): one
  // per_seed entry per seed that has it, in calibration_seeds' order.
  std::vector<int64_t> calibration_seeds;
  std::vector<nlohmann::json> calibration;
  // The guidance scale w the row was evaluated at (RS-Diffuser; NaN for a baseline), and, for its
  // first protocol risk, the same checkpoints at the protocol's other scales (eval/scale_<w>/).
  double scale = std::numeric_limits<double>::quiet_NaN();
  std::map<double, ScalePoint> scales;

  double Mean(const std::string& metric) const { return risk::Mean(values.at(metric)); }
  double Std(const std::string& metric) const { return risk::StdDev(values.at(metric)); }
  bool Has() const { return !seeds.empty(); }
};

std::string Minus(std::string text) {
  if (text.rfind('-', 0) == 0) text = "−" + text.substr(1);
  return text;
}

std::string Spread(double mean, double std, int digits) {
  return Minus(fmt::format("{:.{}f}", mean, digits)) + fmt::format(" ± {:.{}f}", std, digits);
}

// Mean ± std over `seeds` seeds; one seed has no spread: its value alone, not "± 0".
std::string OverSeeds(double mean, double std, size_t seeds, int digits) {
  return seeds < 2 ? Minus(fmt::format("{:.{}f}", mean, digits)) : Spread(mean, std, digits);
}
std::string OverSeeds(const std::vector<double>& values, int digits) {
  return OverSeeds(risk::Mean(values), risk::StdDev(values), values.size(), digits);
}

// The checkpoints evaluated into <eval>/step_<8 digits>/, in ascending order.
std::vector<int64_t> EvaluatedCheckpoints(const fs::path& eval_dir) {
  std::vector<int64_t> steps;
  if (!fs::is_directory(eval_dir)) return steps;
  for (const auto& entry : fs::directory_iterator(eval_dir)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_directory() || name.size() != 13 || name.rfind("step_", 0) != 0 ||
        name.find_first_not_of("0123456789", 5) != std::string::npos) {
      continue;
    }
    steps.push_back(std::stoll(name.substr(5)));
  }
  std::sort(steps.begin(), steps.end());
  return steps;
}

// Whether a cell's training was resumed: its record says so (runners since session 28), or, for
// older records, rsd train's own commands.txt holds a `--resume` run.
bool TrainedInMoreThanOneRun(const nlohmann::json& cell, const fs::path& dir) {
  if (cell.at("train").contains("resumed_from_step")) return cell.at("train").at("resumed_from_step").get<int64_t>() > 0;
  if (!fs::exists(dir / "commands.txt")) return false;
  std::istringstream lines(core::ReadFile(dir / "commands.txt"));
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("rsd train", 0) == 0 && line.find(" --resume") != std::string::npos) return true;
  }
  return false;
}

// Mean training seconds over the cells trained in one run, naming the resumed ones left out.
std::string TrainCost(const std::vector<double>& seconds, size_t resumed) {
  std::string text = seconds.empty() ? "—" : fmt::format("{:.0f}", risk::Mean(seconds));
  if (resumed > 0) text += fmt::format(" ({} resumed, not counted)", resumed);
  return text;
}

// Which of two values wins a column: higher returns, fewer violations.
bool Better(const std::string& metric, double a, double b) {
  return metric == "violations" || metric == "violations_100" ? a < b : a > b;
}

std::optional<eval::PaperNumber> PaperMetric(const eval::PaperResult& p, const std::string& metric) {
  if (metric == "mean") return p.mean;
  if (metric == "median") return p.median;
  if (metric == "cvar_0.1") return p.cvar;
  if (metric == "violations_100") return p.violations_per_100_episodes;
  return std::nullopt;
}

// A row's value of `metric`; violations_100 is the paper's convention (total over 100 episodes).
double Value(const Row& r, const std::string& metric, bool std) {
  const std::string m = metric == "violations_100" ? "violations" : metric;
  const double scale = metric == "violations_100" ? 100.0 : 1.0;
  return scale * (std ? r.Std(m) : r.Mean(m));
}

class Report {
 public:
  explicit Report(const fs::path& out) : out_(out) {
    RSD_CHECK(fs::exists(out / "suite.toml"), "{} holds no suite.toml: is it a folder `rsd suite run` wrote?",
              out.string());
    spec_ = ParseSuite(core::ReadFile(out / "suite.toml"), (out / "suite.toml").string());
    cells_ = SuiteCells(spec_);
    Collect();
  }

  SuiteReportFiles Write() {
    SuiteReportFiles files;
    files.cells_total = static_cast<int>(cells_.size());
    files.cells_found = found_;
    std::string md = "# Suite results\n\n";
    if (!spec_.description.empty()) md += spec_.description + "\n\n";
    md += fmt::format("{} of {} cells finished. Each cell: mean ± std over the seeds that finished (n in the "
                      "`seeds` column; one seed: its value); the paper's value in brackets; **bold**: the best value of the column "
                      "among the rows that use only the offline dataset.\n\n",
                      found_, cells_.size());
    md += NavigationTables();
    md += LocomotionTables();
    md += RiskSweepTables();
    md += Goal();
    md += LearningCurves();
    md += Plots(files);
    md += Protocol();
    files.markdown = out_ / "tables.md";
    files.json = out_ / "tables.json";
    files.csv = out_ / "tables.csv";
    core::WriteFileAtomic(files.markdown, md);
    core::WriteFileAtomic(files.json, Json().dump(2) + "\n");
    core::WriteFileAtomic(files.csv, Csv());
    return files;
  }

 private:
  // Reads every finished cell: cell.json and its eval/<risk>.json files.
  void Collect() {
    for (const SuiteCell& c : cells_) {
      const fs::path dir = CellDir(out_, c);
      if (!CellFinished(out_, c)) continue;
      ++found_;
      const nlohmann::json cell = nlohmann::json::parse(core::ReadFile(dir / "cell.json"));
      std::vector<std::string> risks;
      if (c.method->algo == "rs-diffuser") {
        risks = spec_.protocol.risks;
      } else {
        for (const auto& entry : fs::directory_iterator(dir / "eval")) {
          if (entry.path().extension() == ".json") {
            risks.push_back(nlohmann::json::parse(core::ReadFile(entry.path())).at("risk").get<std::string>());
          }
        }
        std::sort(risks.begin(), risks.end());
      }
      for (const std::string& risk : risks) {
        const fs::path file = dir / "eval" / (eval::RiskFileStem(risk) + ".json");
        RSD_CHECK(fs::exists(file), "cell {} is finished but has no {}; delete {} and rerun `rsd suite run`", c.id,
                  file.string(), (dir / "cell.json").string());
        const nlohmann::json e = nlohmann::json::parse(core::ReadFile(file));
        Row& row = RowFor(c, risk);
        const nlohmann::json& m = e.at("per_seed").at(0);
        row.seeds.push_back(c.seed);
        for (const std::string& metric : kMetrics) row.values[metric].push_back(m.at(metric).get<double>());
        if (TrainedInMoreThanOneRun(cell, dir)) {
          row.train_resumed_seeds.push_back(c.seed);
        } else {
          row.train_cpu_s.push_back(cell.at("train").at("cpu_s").get<double>());
          row.train_wall_s.push_back(cell.at("train").at("wall_s").get<double>());
        }
        row.eval_wall_s.push_back(cell.at("eval").at("wall_s").get<double>());
        const fs::path calibration = dir / "eval" / "calibration" / (eval::RiskFileStem(risk) + ".json");
        if (fs::exists(calibration)) {
          row.calibration_seeds.push_back(c.seed);
          row.calibration.push_back(nlohmann::json::parse(core::ReadFile(calibration)).at("per_seed").at(0));
        }
        if (e.contains("scale")) row.scale = e.at("scale").get<double>();
        if (c.method->algo == "rs-diffuser" && risk == spec_.protocol.risks.front()) {
          for (double w : spec_.protocol.guidance_scales) {
            const fs::path at_w = dir / "eval" / GuidanceScaleDir(w);
            const std::string stem = eval::RiskFileStem(GuidanceScaleRisk(w, risk));
            if (!fs::exists(at_w / (stem + ".json"))) continue;
            ScalePoint& point = row.scales[w];
            point.seeds.push_back(c.seed);
            const nlohmann::json ws = nlohmann::json::parse(core::ReadFile(at_w / (stem + ".json"))).at("per_seed").at(0);
            for (const std::string& metric : kMetrics) point.values[metric].push_back(ws.at(metric).get<double>());
            const fs::path check = at_w / "calibration" / (stem + ".json");
            if (fs::exists(check)) AddFirstDecision(nlohmann::json::parse(core::ReadFile(check)).at("per_seed").at(0), point);
          }
        }
        if (data_.count(c.dataset_id) == 0 && fs::exists(dir / "dataset.json")) {
          data_[c.dataset_id] = nlohmann::json::parse(core::ReadFile(dir / "dataset.json"));
        }
        row.steps.push_back(cell.at("steps").get<int64_t>());
        row.blas_kernel = e.value("blas_kernel", "");
        row.cpu = cell.value("cpu", "");
        row.options = e.value("options", nlohmann::json::array());
        // The runner evaluated the checkpoint nearest each fraction, so the nearest evaluated one is
        // it: read from eval/ alone, the curve needs no weights (an exported folder has none).
        const std::vector<int64_t> evaluated = EvaluatedCheckpoints(dir / "eval");
        for (size_t k = 0; k < spec_.protocol.curve.size(); ++k) {
          const int64_t step = NearestCheckpoint(evaluated, spec_.protocol.curve[k], c.steps);
          const fs::path point = dir / "eval" / fmt::format("step_{:08d}", step) / (eval::RiskFileStem(risk) + ".json");
          if (step < 0 || !fs::exists(point)) continue;
          const nlohmann::json pm = nlohmann::json::parse(core::ReadFile(point)).at("per_seed").at(0);
          for (const std::string& metric : kMetrics) row.curve[k][metric].push_back(pm.at(metric).get<double>());
        }
      }
    }
  }

  Row& RowFor(const SuiteCell& c, const std::string& risk) {
    for (Row& r : rows_) {
      if (r.dataset == c.dataset_id && r.method == c.method && r.risk == risk) return r;
    }
    Row r;
    r.dataset = c.dataset_id;
    r.task = c.task;
    r.quality = c.quality;
    r.method = c.method;
    r.risk = risk;
    rows_.push_back(r);
    return rows_.back();
  }

  // The row that represents `method` on `dataset` in Tables 1-2: RS-Diffuser's first protocol
  // risk, a baseline's own (trained) risk.
  const Row* TableRow(const std::string& dataset, const SuiteMethod& method) const {
    for (const Row& r : rows_) {
      if (r.dataset != dataset || r.method != &method) continue;
      if (method.algo != "rs-diffuser" || r.risk == spec_.protocol.risks.front()) return &r;
    }
    return nullptr;
  }

  // A row's training seconds, or for a models_from row whose models it shares (it trained none).
  std::string RowTrainCost(const SuiteMethod& m, const std::vector<double>& seconds, size_t resumed) const {
    if (m.models_from.empty()) return TrainCost(seconds, resumed);
    for (const SuiteMethod& x : spec_.methods) {
      if (x.name == m.models_from) return "models of " + x.label;
    }
    return "models of " + m.models_from;
  }

  std::string Label(const SuiteMethod& m) const {
    std::string label = m.label;
    if (m.privileged) label += " *(privileged: not a standard offline dataset's information)*";
    else if (m.extra) label += " *(rsd extra, not in the paper)*";
    return label;
  }

  // Where the paper's RS-Diffuser row stands on CVaR_0.1 among the paper's baselines on one
  // dataset (mean over each row's finished seeds): the comparison the paper's claim rests on, in
  // one sentence. Empty while the row or every baseline is missing.
  // The paper's comparison on one dataset: its RS-Diffuser row (the first that is neither extra nor
  // privileged; null while unfinished) and the baselines' rows that finished.
  struct PaperComparison {
    const Row* ours = nullptr;
    std::vector<const Row*> baselines;
  };
  PaperComparison PaperRows(const std::string& dataset) const {
    PaperComparison p;
    for (const SuiteMethod& m : spec_.methods) {
      if (m.extra || m.privileged) continue;
      const Row* r = TableRow(dataset, m);
      if (r == nullptr) continue;
      if (m.algo == "rs-diffuser") {
        if (p.ours == nullptr) p.ours = r;
      } else {
        p.baselines.push_back(r);
      }
    }
    return p;
  }

  std::string Standing(const std::string& dataset) const {
    auto [ours, baselines] = PaperRows(dataset);
    if (ours == nullptr || baselines.empty()) return "";
    std::sort(baselines.begin(), baselines.end(),
              [](const Row* a, const Row* b) { return a->Mean("cvar_0.1") > b->Mean("cvar_0.1"); });
    std::string ahead, behind;
    for (const Row* r : baselines) {
      const std::string entry = fmt::format("{} ({})", r->method->label, Minus(fmt::format("{:.2f}", r->Mean("cvar_0.1"))));
      std::string& list = r->Mean("cvar_0.1") > ours->Mean("cvar_0.1") ? ahead : behind;
      list += (list.empty() ? "" : ", ") + entry;
    }
    return fmt::format("{} (`{}`, {} seeds) on CVaR_0.1, {}: behind {}; ahead of {}.\n\n", ours->method->label,
                       ours->risk, ours->seeds.size(), Minus(fmt::format("{:.2f}", ours->Mean("cvar_0.1"))),
                       ahead.empty() ? "none" : ahead, behind.empty() ? "none" : behind);
  }

  // The best value of `metric` among the non-privileged rows of `rows`.
  std::optional<double> Best(const std::vector<const Row*>& rows, const std::string& metric) const {
    std::optional<double> best;
    for (const Row* r : rows) {
      if (r == nullptr || r->method->privileged) continue;
      const double v = Value(*r, metric, false);
      if (!best || Better(metric, v, *best)) best = v;
    }
    return best;
  }

  // Our value (mean ± std over seeds, bold when best) and the paper's in brackets, printed with
  // the paper's own decimals (one for navigation, none for locomotion).
  std::string ValueCell(const Row* r, const std::string& metric, int digits, const std::optional<double>& best,
                        const std::optional<eval::PaperResult>& paper, int paper_digits) const {
    std::string cell = "—";
    if (r != nullptr) {
      cell = OverSeeds(Value(*r, metric, false), Value(*r, metric, true), r->seeds.size(), digits);
      if (best && !r->method->privileged && Value(*r, metric, false) == *best) cell = "**" + cell + "**";
    }
    if (paper) {
      if (const auto n = PaperMetric(*paper, metric)) cell += " (" + eval::FormatPaperNumber(*n, paper_digits) + ")";
    }
    return cell;
  }

  std::string NavigationTables() const {
    std::string md;
    for (const SuiteTask& task : spec_.tasks) {
      if (!IsNavigation(task.env)) continue;
      const std::string dataset = task.name + "-" + task.qualities.front();
      md += fmt::format("## Table 2: {} ({} steps)\n\n", task.env, task.steps);
      md += "| method | seeds | mean | median | CVaR_0.1 | violations / episode | violations / 100 episodes | goal "
            "reached | train CPU s / seed |\n|---|---|---|---|---|---|---|---|---|\n";
      std::vector<const Row*> rows;
      for (const SuiteMethod& m : spec_.methods) rows.push_back(TableRow(dataset, m));
      const std::vector<std::string> metrics = {"mean", "median", "cvar_0.1", "violations", "violations_100"};
      std::map<std::string, std::optional<double>> best;
      for (const std::string& metric : metrics) best[metric] = Best(rows, metric);
      for (size_t i = 0; i < spec_.methods.size(); ++i) {
        const SuiteMethod& m = spec_.methods[i];
        const Row* r = rows[i];
        const std::optional<eval::PaperResult> paper =
            m.extra || m.privileged ? std::nullopt : eval::PaperResultFor(m.algo, task.env, "");
        md += fmt::format("| {} | {} ", Label(m), r ? static_cast<int>(r->seeds.size()) : 0);
        for (const std::string& metric : metrics) {
          md += "| " + ValueCell(r, metric, metric == "violations" ? 2 : metric == "violations_100" ? 1 : 2,
                                 best.at(metric), paper, 1) + " ";
        }
        md += r ? fmt::format("| {:.0f} % | {} |\n", 100 * r->Mean("goal_reached"), RowTrainCost(m, r->train_cpu_s, r->train_resumed_seeds.size()))
                : "| — | — |\n";
      }
      md += "\nViolations: steps inside the risky region per episode, and the same summed over 100 episodes (the "
            "paper's tables give the sum; BASELINES.md §0). The paper ran its own data and budget: its numbers are "
            "context, not a paired comparison.\n\n";
      md += Standing(dataset);
    }
    return md;
  }

  std::string LocomotionTables() const {
    std::string md;
    for (const SuiteTask& task : spec_.tasks) {
      if (IsNavigation(task.env)) continue;
      md += fmt::format("## Table 1: {} ({} steps)\n\n| method ", task.env, task.steps);
      std::string rule = "|---";
      for (const std::string& q : task.qualities) {
        md += fmt::format("| {} CVaR_0.1 | {} mean | seeds ", q, q);
        rule += "|---|---|---";
      }
      md += "|\n" + rule + "|\n";
      for (const SuiteMethod& m : spec_.methods) {
        md += "| " + Label(m) + " ";
        for (const std::string& q : task.qualities) {
          const std::string dataset = task.name + "-" + q;
          std::vector<const Row*> rows;
          for (const SuiteMethod& other : spec_.methods) rows.push_back(TableRow(dataset, other));
          const Row* r = TableRow(dataset, m);
          const std::optional<eval::PaperResult> paper =
              m.extra || m.privileged ? std::nullopt : eval::PaperResultFor(m.algo, task.env, q);
          md += "| " + ValueCell(r, "cvar_0.1", 0, Best(rows, "cvar_0.1"), paper, 0) + " | " +
                ValueCell(r, "mean", 0, Best(rows, "mean"), paper, 0) +
                fmt::format(" | {} ", r ? static_cast<int>(r->seeds.size()) : 0);
        }
        md += "|\n";
      }
      md += "\nThe paper's values are on D4RL's data; here every method trains on the dataset this suite made. "
            "Known problem of the paper's table: in the Walker2d and Hopper \"mixed\" columns several CVaR_0.1 "
            "values exceed the mean, which no sample of returns allows (BASELINES.md §0).\n\n";
      for (const std::string& q : task.qualities) {
        const std::string standing = Standing(task.name + "-" + q);
        if (!standing.empty()) md += q + ": " + standing;
      }
    }
    return md;
  }

  // Risk-aversion order of a risk spec: cvar/var α (small α: averse) < mean < upper α.
  static double AversionOrder(const std::string& risk) {
    const size_t colon = risk.find(':');
    const std::string kind = risk.substr(0, colon);
    const double alpha = colon == std::string::npos ? 0.0 : std::stod(risk.substr(colon + 1));
    if (kind == "cvar" || kind == "var") return alpha;
    if (kind == "mean") return 1.0;
    if (kind == "upper") return 2.0 - alpha;
    return 3.0;
  }

  // The dial works when the tail is best at the averse end and violations rise toward the
  // seeking end: {CVaR_0.1 falls, violations rise} over sequences sorted averse → seeking.
  static std::pair<bool, bool> DialOrder(const std::vector<double>& cvar, const std::vector<double>& violations) {
    bool falls = true, rise = true;
    for (size_t i = 1; i < cvar.size(); ++i) {
      falls = falls && cvar[i] <= cvar[i - 1];
      rise = rise && violations[i] >= violations[i - 1];
    }
    return {falls, rise};
  }

  // The same order test on each seed evaluated at every risk of `rows` (sorted averse → seeking):
  // a mean over seeds can be ordered while no single model is, or the other way round.
  static std::string SeedBySeedOrder(const std::vector<const Row*>& rows) {
    int seeds = 0, cvar_ordered = 0, violations_ordered = 0;
    for (size_t k = 0; k < rows.front()->seeds.size(); ++k) {
      const int64_t seed = rows.front()->seeds[k];
      std::vector<double> cvar, violations;
      for (const Row* r : rows) {
        const auto at = std::find(r->seeds.begin(), r->seeds.end(), seed);
        if (at == r->seeds.end()) break;
        const size_t i = static_cast<size_t>(at - r->seeds.begin());
        cvar.push_back(r->values.at("cvar_0.1")[i]);
        violations.push_back(r->values.at("violations")[i]);
      }
      if (cvar.size() != rows.size()) continue;
      ++seeds;
      const auto [falls, rise] = DialOrder(cvar, violations);
      cvar_ordered += falls ? 1 : 0;
      violations_ordered += rise ? 1 : 0;
    }
    if (seeds == 0) return "";
    return fmt::format(" Seed by seed: CVaR_0.1 ordered in {} of {}, violations in {} of {}.", cvar_ordered, seeds,
                       violations_ordered, seeds);
  }

  // `method`'s rows on `dataset` at the protocol's risks, sorted averse → seeking.
  std::vector<const Row*> SweepRows(const std::string& dataset, const SuiteMethod& method) const {
    std::vector<const Row*> rows;
    for (const std::string& risk : spec_.protocol.risks) {
      for (const Row& r : rows_) {
        if (r.dataset == dataset && r.method == &method && r.risk == risk) rows.push_back(&r);
      }
    }
    std::sort(rows.begin(), rows.end(),
              [](const Row* a, const Row* b) { return AversionOrder(a->risk) < AversionOrder(b->risk); });
    return rows;
  }

  // DialOrder of the sweep's means over seeds.
  static std::pair<bool, bool> MeansOrder(const std::vector<const Row*>& rows) {
    std::vector<double> cvar_means, violation_means;
    for (const Row* r : rows) {
      cvar_means.push_back(r->Mean("cvar_0.1"));
      violation_means.push_back(r->Mean("violations"));
    }
    return DialOrder(cvar_means, violation_means);
  }

  std::string RiskSweepTables() const {
    std::string md;
    for (const SuiteMethod& m : spec_.methods) {
      if (m.algo != "rs-diffuser" || spec_.protocol.risks.size() < 2) continue;
      for (const SuiteTask& task : spec_.tasks) {
        for (const std::string& q : task.qualities) {
          const std::string dataset = task.name + "-" + q;
          const std::vector<const Row*> rows = SweepRows(dataset, m);
          if (rows.empty()) continue;
          const bool nav = IsNavigation(task.env);
          md += fmt::format("## Table 3: {} risk sweep on {}\n\n", Label(m), dataset);
          md += fmt::format("| risk (averse → seeking) | seeds | mean | median | CVaR_0.1 | violations / episode | {} |\n",
                            nav ? "goal reached" : "fell");
          md += "|---|---|---|---|---|---|---|\n";
          for (const Row* r : rows) {
            const std::optional<eval::PaperResult> paper = eval::PaperRiskSweepFor(task.env, q, r->risk);
            md += fmt::format("| `{}` | {} | {} | {} | {} | {} | {:.0f} % |\n", r->risk, r->seeds.size(),
                              ValueCell(r, "mean", nav ? 2 : 0, std::nullopt, paper, 0),
                              ValueCell(r, "median", nav ? 2 : 0, std::nullopt, std::nullopt, 0),
                              ValueCell(r, "cvar_0.1", nav ? 2 : 0, std::nullopt, paper, 0),
                              ValueCell(r, "violations", 2, std::nullopt, std::nullopt, 0),
                              100 * r->Mean(nav ? "goal_reached" : "fell"));
          }
          const auto [cvar_falls, violations_rise] = MeansOrder(rows);
          md += fmt::format("\nOrdered from risk-averse to risk-seeking: CVaR_0.1 {} and violations per episode {}.",
                            cvar_falls ? "falls (ordered)" : "does **not** fall monotonically",
                            violations_rise ? "rise (ordered)" : "do **not** rise monotonically");
          md += SeedBySeedOrder(rows) + "\n\n";
        }
      }
    }
    return md;
  }

  // Issue #20's goal per dataset — the paper's RS-Diffuser row ahead of every baseline on CVaR_0.1,
  // its risk sweep ordered — and, when the suite checked it, why not: the guiding critic's
  // predictions against the returns that followed (eval/calibration.h). Guidance climbs the
  // critic's quantiles, so a critic that misjudges the planner's own decisions cannot order the dial.
  std::string Goal() const {
    std::string md;
    for (const SuiteTask& task : spec_.tasks) {
      for (const std::string& q : task.qualities) {
        const std::string dataset = task.name + "-" + q;
        const PaperComparison paper = PaperRows(dataset);
        if (paper.ours == nullptr) continue;
        const Row* ours = paper.ours;
        const SuiteMethod* paper_method = ours->method;
        std::string ahead;
        const int baselines = static_cast<int>(paper.baselines.size());
        for (const Row* r : paper.baselines) {
          if (r->Mean("cvar_0.1") > ours->Mean("cvar_0.1")) ahead += (ahead.empty() ? "" : ", ") + r->method->label;
        }
        const std::vector<const Row*> sweep = SweepRows(dataset, *paper_method);
        const auto [cvar_falls, violations_rise] = MeansOrder(sweep);
        const bool ordered = sweep.size() >= 2 && cvar_falls && violations_rise;
        md += fmt::format("## The goal on {}\n\n", dataset);
        md += fmt::format(
            "{} (`{}`) ahead of every baseline on CVaR_0.1 and its risk sweep ordered (means over seeds): **{}** — "
            "{}; sweep {}.\n\n",
            paper_method->label, ours->risk,
            !ahead.empty() || baselines == 0 ? "not met" : sweep.size() < 2 ? "half met" : ordered ? "met" : "not met",
            baselines == 0  ? "no baseline finished yet"
            : ahead.empty() ? fmt::format("ahead of every baseline that finished ({})", baselines)
                            : "behind " + ahead,
            sweep.size() < 2 ? "not run (one risk)" : ordered ? "ordered" : "not ordered");
        md += DataCoverage(dataset);
        md += CalibrationTable(dataset);
        md += GuidanceScaleTable(dataset);
      }
    }
    return md;
  }

  // What the critic's lower tail is learnt from: how often the behaviour data entered the risky
  // region and was penalised there (the cells' dataset.json, written by rsd train).
  std::string DataCoverage(const std::string& dataset) const {
    const auto found = data_.find(dataset);
    if (found == data_.end()) return "";
    const nlohmann::json& d = found->second;
    const auto count = [&](const char* key) { return d.value(key, int64_t{-1}); };
    if (count("transitions") < 0 || count("violations") < 0 || count("penalties") < 0) return "";
    const double transitions = static_cast<double>(std::max<int64_t>(1, count("transitions")));
    std::string md = fmt::format(
        "The data the critic learns the tail from: {} transitions in {} episodes; {} steps ({:.1f} %) in the risky "
        "region",
        count("transitions"), count("episodes"), count("violations"), 100.0 * static_cast<double>(count("violations")) / transitions);
    if (count("episodes_with_violations") >= 0) md += fmt::format(", in {} episodes", count("episodes_with_violations"));
    md += fmt::format("; {} penalties", count("penalties"));
    if (count("episodes_with_penalties") >= 0) md += fmt::format(", in {} episodes", count("episodes_with_penalties"));
    if (count("violations") > 0) {
      md += fmt::format(" ({:.3f} per risky step)",
                        static_cast<double>(count("penalties")) / static_cast<double>(count("violations")));
    }
    return md + ".\n\n";
  }

  // Issue #20's guidance-scale check: RS-Diffuser's first risk at the protocol's other scales
  // beside the preset's (same checkpoints, episodes and penalty streams). w = 0 is the planner
  // alone; a critic that guidance exploits shows as predicted CVaR_0.1 rising above the realised
  // one as w grows. Diagnostic only: the tables keep the preset's scale (no choice on evaluation
  // episodes).
  std::string GuidanceScaleTable(const std::string& dataset) const {
    std::string body;
    bool navigation = true;
    for (const SuiteMethod& m : spec_.methods) {
      const Row* preset = m.algo == "rs-diffuser" ? TableRow(dataset, m) : nullptr;
      if (preset == nullptr || preset->scales.empty()) continue;
      navigation = IsNavigation(preset->task->env);
      // The preset's row over the seeds every other scale has (a paired comparison: exported
      // cells without weights have no other scale).
      const auto paired = [&](int64_t seed) {
        return std::all_of(preset->scales.begin(), preset->scales.end(), [&](const auto& scale) {
          const std::vector<int64_t>& seeds = scale.second.seeds;
          return std::find(seeds.begin(), seeds.end(), seed) != seeds.end();
        });
      };
      ScalePoint own;
      for (size_t i = 0; i < preset->seeds.size(); ++i) {
        if (!paired(preset->seeds[i])) continue;
        own.seeds.push_back(preset->seeds[i]);
        for (const auto& [metric, values] : preset->values) own.values[metric].push_back(values[i]);
      }
      for (size_t i = 0; i < preset->calibration.size(); ++i) {
        if (paired(preset->calibration_seeds[i])) AddFirstDecision(preset->calibration[i], own);
      }
      std::map<double, const ScalePoint*> points;
      for (const auto& [w, point] : preset->scales) points[w] = &point;
      if (!std::isnan(preset->scale) && points.count(preset->scale) == 0 && !own.seeds.empty()) {
        points[preset->scale] = &own;
      }
      for (const auto& [w, point] : points) {
        const bool is_preset = point == &own;
        const std::string check = point->first_predicted.empty()
                                      ? "—"
                                      : OverSeeds(point->first_predicted, 2) + " / " + OverSeeds(point->first_realised, 2);
        body += fmt::format("| {} | {}{} | {} | {} | {} | {} | {:.0f} % | {} |\n", Label(m), w,
                            w == 0 ? " (no guidance)" : is_preset ? " (preset)" : "", point->seeds.size(),
                            OverSeeds(point->values.at("mean"), 2), OverSeeds(point->values.at("cvar_0.1"), 2),
                            OverSeeds(point->values.at("violations"), 2),
                            100 * risk::Mean(point->values.at(navigation ? "goal_reached" : "fell")),
                            check);
      }
    }
    if (body.empty()) return "";
    const std::string end = navigation ? "goal reached" : "fell";  // the dataset's task, not the suite's first
    std::string md = fmt::format("### Guidance scale on {}\n\n", dataset);
    md += fmt::format(
        "RS-Diffuser's `{}` row at other guidance scales w, the same final checkpoints, episodes and penalty streams "
        "(`[protocol] guidance_scales`; w = 0: the planner alone); the preset's row over the seeds the other scales "
        "have. A diagnostic: the tables above keep the preset's scale.\n\n",
        spec_.protocol.risks.front());
    md += fmt::format("| method | scale w | seeds | mean | CVaR_0.1 | violations / episode | {} | first decision's "
                      "CVaR_0.1: predicted / realised |\n|---|---|---|---|---|---|---|---|\n",
                      end);
    md += body;
    md += "\nReading it: a predicted CVaR_0.1 that rises above the realised one as w grows means guidance finds the "
          "plans the critic overrates (it climbs the critic's errors rather than the return's tail).\n\n";
    return md;
  }

  // Does guidance climb what it aims at, on the critic's own terms? Per seed with both checks, the
  // first executed plan's predicted CVaR_0.1 under the sweep's most averse risk against under
  // `mean` (same start states, same critic): guiding by the tail should score the tail higher.
  std::string GuidanceClimbs(const std::string& dataset, const SuiteMethod& m) const {
    const std::vector<const Row*> rows = SweepRows(dataset, m);
    const Row* neutral = nullptr;
    for (const Row* r : rows) {
      if (r->risk == "mean") neutral = r;
    }
    if (rows.empty() || neutral == nullptr || rows.front() == neutral) return "";
    const Row* averse = rows.front();
    const auto predicted = [](const nlohmann::json& c) {
      return c.at("first_decision").at("predicted_cvar").get<double>();
    };
    std::vector<double> a, n;
    int higher = 0;
    for (size_t i = 0; i < averse->calibration_seeds.size(); ++i) {
      const auto at = std::find(neutral->calibration_seeds.begin(), neutral->calibration_seeds.end(),
                                averse->calibration_seeds[i]);
      if (at == neutral->calibration_seeds.end()) continue;
      a.push_back(predicted(averse->calibration[i]));
      n.push_back(predicted(neutral->calibration[static_cast<size_t>(at - neutral->calibration_seeds.begin())]));
      higher += a.back() >= n.back() ? 1 : 0;
    }
    if (a.empty()) return "";
    const int seeds = static_cast<int>(a.size());
    return fmt::format(
        "{}: guided by `{}`, the first executed plan's predicted CVaR_0.1 is at least that of the `mean`-guided "
        "plan in {} of {} seeds ({} against {}){}.\n\n",
        m.label, averse->risk, higher, seeds, Minus(fmt::format("{:.2f}", risk::Mean(a))),
        Minus(fmt::format("{:.2f}", risk::Mean(n))),
        2 * higher < seeds ? " — on the critic's own quantiles, risk-averse guidance does not raise the tail it climbs"
                           : "");
  }

  std::string CalibrationTable(const std::string& dataset) const {
    std::string body, outside, climbs;
    for (const SuiteMethod& m : spec_.methods) {
      if (m.algo != "rs-diffuser") continue;
      climbs += GuidanceClimbs(dataset, m);
      for (const Row* r : SweepRows(dataset, m)) {
        if (r->calibration.empty()) continue;
        std::map<std::string, std::vector<double>> v;
        for (const nlohmann::json& c : r->calibration) {
          v["decisions"].push_back(c.at("all_decisions").at("decisions").get<double>());
          v["coverage_error"].push_back(c.at("coverage_error").get<double>());
          v["first_predicted"].push_back(c.at("first_decision").at("predicted_cvar").get<double>());
          v["first_realised"].push_back(c.at("first_decision").at("realised_cvar").get<double>());
          v["all_predicted"].push_back(c.at("all_decisions").at("predicted_cvar").get<double>());
          v["all_realised"].push_back(c.at("all_decisions").at("realised_cvar").get<double>());
          v["rank"].push_back(c.at("rank_correlation_cvar").get<double>());
        }
        // Coverage of one level from n decisions has standard error ≤ sqrt(0.25 / n): a calibrated
        // critic's mean error over the levels stays below four of them.
        const double decisions = risk::Mean(v.at("decisions"));
        const double band = 4 * std::sqrt(0.25 / std::max(1.0, decisions));
        const double error = risk::Mean(v.at("coverage_error"));
        body += fmt::format("| {} | `{}` | {} | {:.0f} | {} | {:.3f} | {} / {} | {} / {} | {} |\n", Label(m), r->risk,
                            r->calibration.size(), decisions, OverSeeds(v.at("coverage_error"), 3), band,
                            OverSeeds(v.at("first_predicted"), 2), OverSeeds(v.at("first_realised"), 2),
                            OverSeeds(v.at("all_predicted"), 2), OverSeeds(v.at("all_realised"), 2),
                            OverSeeds(v.at("rank"), 2));
        if (error > band) {
          outside += fmt::format("{}{} `{}` ({:.3f} > {:.3f})", outside.empty() ? "" : ", ", m.label, r->risk, error, band);
        }
      }
    }
    if (body.empty()) {
      return spec_.protocol.calibration
                 ? "No critic calibration recorded yet (the cells that have weights get it from `rsd suite run`).\n\n"
                 : "The suite did not check the guiding critic: `[protocol] calibration = true` and `rsd suite run` "
                   "add the check to every RS-Diffuser cell that still has its weights.\n\n";
    }
    std::string md = fmt::format("### Why: the guiding critic against what happened on {}\n\n", dataset);
    md += "| method | risk | seeds | decisions / seed | coverage error | calibrated below | CVaR_0.1 at the first "
          "decision: predicted / realised | CVaR_0.1 over all decisions: predicted / realised | rank correlation |\n"
          "|---|---|---|---|---|---|---|---|---|\n";
    md += body;
    md += "\nAt every decision the critic's quantiles of the plan that was executed are compared with the discounted "
          "return-to-go that followed it (the critic's own target, eq. 6; `rsd eval --calibration`). Coverage error: "
          "mean over the quantile levels τ_i of |P(G ≤ z_i) − τ_i|, below 4·sqrt(0.25 / decisions) for a calibrated "
          "critic. Predicted above realised: the critic is optimistic about the tail guidance climbs. Rank "
          "correlation: Spearman of each decision's predicted CVaR_0.1 against its return — whether the critic tells "
          "the risky decisions from the rest. Units: discounted returns-to-go, not the episode returns above.\n\n";
    md += outside.empty() ? "Every row is inside its calibrated band.\n\n"
                          : "Outside the calibrated band: " + outside + ".\n\n";
    return md + climbs;
  }

  // CVaR_0.1 and mean at each learning-curve point and at the end: was a method still improving?
  std::string LearningCurves() const {
    if (spec_.protocol.curve.empty()) return "";
    std::string md;
    for (const SuiteTask& task : spec_.tasks) {
      for (const std::string& q : task.qualities) {
        const std::string dataset = task.name + "-" + q;
        const int digits = IsNavigation(task.env) ? 2 : 0;
        std::string header = "| method ", rule = "|---";
        for (double f : spec_.protocol.curve) {
          header += fmt::format("| {:.0f} % of the steps ", 100 * f);
          rule += "|---";
        }
        std::string body;
        for (const SuiteMethod& m : spec_.methods) {
          const Row* r = TableRow(dataset, m);
          if (r == nullptr) continue;
          body += "| " + Label(m) + " ";
          for (size_t k = 0; k < spec_.protocol.curve.size(); ++k) {
            const auto point = r->curve.find(k);
            if (point == r->curve.end()) {
              body += "| — ";
              continue;
            }
            const auto& v = point->second;
            body += fmt::format("| {} / {} ({}) ", OverSeeds(v.at("cvar_0.1"), digits), OverSeeds(v.at("mean"), digits),
                                v.at("mean").size());
          }
          body += fmt::format("| {} / {} ({}) |\n", OverSeeds(r->values.at("cvar_0.1"), digits),
                              OverSeeds(r->values.at("mean"), digits), r->seeds.size());
        }
        if (body.empty()) continue;
        md += fmt::format("## Learning curves: {} (CVaR_0.1 / mean, seeds in brackets)\n\n", dataset);
        md += header + "| final |\n" + rule + "|---|\n" + body + "\n";
      }
    }
    if (!md.empty()) {
      md += "Each point is the saved checkpoint nearest that fraction of the budget, evaluated with the same "
            "protocol; the tables above use the final checkpoint only.\n\n";
    }
    return md;
  }

  std::string Plots(SuiteReportFiles& files) const {
    std::string md = "## CVaR_0.1 against mean\n\n";
    bool any = false;
    for (const SuiteTask& task : spec_.tasks) {
      for (const std::string& q : task.qualities) {
        const std::string dataset = task.name + "-" + q;
        std::vector<eval::RiskReturnPoint> points;
        for (const SuiteMethod& m : spec_.methods) {
          if (const Row* r = TableRow(dataset, m)) {
            points.push_back({m.label, r->Mean("mean"), r->Std("mean"), r->Mean("cvar_0.1"), r->Std("cvar_0.1"), false});
          }
          const auto paper = m.extra || m.privileged ? std::nullopt
                                                     : eval::PaperResultFor(m.algo, task.env, IsNavigation(task.env) ? "" : q);
          if (paper && paper->mean && paper->cvar) {
            points.push_back({m.label, paper->mean->mean, 0, paper->cvar->mean, 0, true});
          }
        }
        if (std::none_of(points.begin(), points.end(), [](const auto& p) { return !p.paper; })) continue;
        const fs::path png = out_ / "plots" / (dataset + ".png");
        core::CreateDirectories(png.parent_path());
        if (eval::PlotRiskReturn(png, points, fmt::format("{} ({} data): final checkpoints, {} episodes per seed", task.env, q, spec_.protocol.episodes))) {
          md += fmt::format("![{}](plots/{}.png)\n\n", dataset, dataset);
          files.plots.push_back(png);
          any = true;
        }
      }
    }
    if (!any) md += "No pictures (no finished cell yet, or gnuplot is not installed: `scripts/setup-deps.sh`).\n\n";
    return md;
  }

  std::string Protocol() const {
    std::string md = "## Protocol\n\n";
    md += fmt::format(
        "- Every method trains on the same dataset per task and quality (below), for the steps in each table's title "
        "(method overrides listed below), and is evaluated at its **final** checkpoint: no selection on evaluation "
        "episodes.\n- {} evaluation episodes per seed with evaluation seed {}: the same start states and penalty "
        "streams for every method, seed and risk (paired comparison).\n- RS-Diffuser's row in Tables 1-2 is `{}`; "
        "its other risks are in Table 3. Baselines act at the risk they were trained for.\n"
        "- Rows marked *rsd extra* use a setting the paper does not have; rows marked *privileged* read what a "
        "standard offline dataset does not hold (e.g. redrawn penalties from `infos/penalty_shift`) and never win a "
        "column.\n\n",
        spec_.protocol.episodes, spec_.protocol.eval_seed, spec_.protocol.risks.front());
    md += "| method | algo | preset | train settings | eval settings | steps | train wall s / seed | train CPU s / "
          "seed | eval wall s / seed |\n|---|---|---|---|---|---|---|---|---|\n";
    std::set<std::string> cpus, kernels;
    for (const SuiteMethod& m : spec_.methods) {
      std::vector<double> wall, cpu, eval_wall;
      std::set<int64_t> steps;
      size_t resumed = 0;
      for (const Row& r : rows_) {
        if (r.method != &m || (m.algo == "rs-diffuser" && r.risk != spec_.protocol.risks.front())) continue;
        resumed += r.train_resumed_seeds.size();
        wall.insert(wall.end(), r.train_wall_s.begin(), r.train_wall_s.end());
        cpu.insert(cpu.end(), r.train_cpu_s.begin(), r.train_cpu_s.end());
        eval_wall.insert(eval_wall.end(), r.eval_wall_s.begin(), r.eval_wall_s.end());
        steps.insert(r.steps.begin(), r.steps.end());
        if (!r.cpu.empty()) cpus.insert(r.cpu);
        if (!r.blas_kernel.empty()) kernels.insert(r.blas_kernel);
      }
      std::string step_list;
      for (int64_t s : steps) step_list += (step_list.empty() ? "" : ", ") + std::to_string(s);
      std::string train_set, eval_args;
      for (const auto& s : m.train_set) train_set += (train_set.empty() ? "`" : " `") + s + "`";
      for (const auto& s : m.eval_args) eval_args += (eval_args.empty() ? "`" : " `") + s + "`";
      md += fmt::format("| {} | {} | `{}` | {} | {} | {} | {} | {} | {} |\n", m.label, m.algo, m.config, train_set,
                        eval_args, step_list, RowTrainCost(m, wall, resumed), RowTrainCost(m, cpu, resumed),
                        eval_wall.empty() ? "—" : fmt::format("{:.0f}", risk::Mean(eval_wall)));
    }
    md += "\nEach method's algorithm settings as its evaluations record them (CPU-speed variants included); the "
          "complete resolved config is each cell's `config.toml`:\n\n";
    for (const SuiteMethod& m : spec_.methods) {
      for (const Row& r : rows_) {
        if (r.method != &m || r.options.empty()) continue;
        std::string list;
        for (const auto& o : r.options) list += (list.empty() ? "`" : ", `") + o.get<std::string>() + "`";
        md += fmt::format("<details><summary>{}</summary>\n\n{}\n\n</details>\n\n", m.label, list);
        break;
      }
    }
    md += "## Data\n\n| dataset | file | transitions | episodes | return mean | CVaR_0.1 | "
          "violations / episode | recipe |\n|---|---|---|---|---|---|---|---|\n";
    for (const SuiteDataset& d : SuiteDatasets(spec_, out_)) {
      // Any finished cell on this dataset holds its summary (rsd train's dataset.json).
      for (const SuiteCell& c : cells_) {
        const fs::path record = CellDir(out_, c) / "dataset.json";
        if (c.dataset_id != d.id || !fs::exists(record)) continue;
        const nlohmann::json j = nlohmann::json::parse(core::ReadFile(record));
        const double episodes = std::max(1.0, j.at("episodes").get<double>());
        // An exported folder holds no datasets: say so rather than name a file that is not there.
        const std::string file = fs::exists(d.path) ? fmt::format("`{}`", d.path.string())
                                                    : "not in this folder (the recipe re-creates it)";
        md += fmt::format("| {} | {} | {} | {} | {} | {} | {:.2f} | `{}` |\n", d.id, file,
                          j.at("transitions").get<int64_t>(), j.at("episodes").get<int64_t>(),
                          Minus(fmt::format("{:.2f}", j.at("return_mean").get<double>())),
                          Minus(fmt::format("{:.2f}", j.at("return_cvar_0.1").get<double>())),
                          j.at("violations").get<double>() / episodes,
                          j.value("metadata", nlohmann::json::object()).value("command", std::string("?")));
        break;
      }
    }
    std::string cpu_list, kernel_list;
    for (const auto& c : cpus) cpu_list += (cpu_list.empty() ? "" : "; ") + c;
    for (const auto& k : kernels) kernel_list += (kernel_list.empty() ? "" : ", ") + k;
    md += fmt::format("\nMachine: {} (BLAS kernels: {}). Each cell ran single-threaded, `--jobs` at a time: CPU "
                      "seconds are the comparable cost. A cell resumed after its runner stopped records only its last "
                      "run's seconds, so resumed cells are left out of the cost columns (and named there).\n\nMade by `rsd suite report {}` from `suite.toml` and the "
                      "cells under `cells/`.\n",
                      cpu_list.empty() ? "—" : cpu_list, kernel_list.empty() ? "—" : kernel_list, out_.string());
    return md;
  }

  nlohmann::json Json() const {
    nlohmann::json rows = nlohmann::json::array();
    for (const Row& r : rows_) {
      nlohmann::json metrics;
      for (const std::string& m : kMetrics) {
        metrics[m] = {{"mean", r.Mean(m)}, {"std", r.Std(m)}, {"per_seed", r.values.at(m)}};
      }
      const auto paper = eval::PaperResultFor(r.method->algo, r.task->env, IsNavigation(r.task->env) ? "" : r.quality);
      nlohmann::json p = nullptr;
      if (paper && !r.method->extra && !r.method->privileged) {
        p = nlohmann::json::object();
        for (const std::string m : {"mean", "median", "cvar_0.1", "violations_100"}) {
          if (auto n = PaperMetric(*paper, m)) p[m] = {{"mean", n->mean}, {"std", n->std}};
        }
      }
      nlohmann::json curve = nlohmann::json::array();
      for (const auto& [k, values] : r.curve) {
        nlohmann::json point = {{"fraction", spec_.protocol.curve[k]}, {"seeds", values.at("mean").size()}};
        for (const std::string& m : kMetrics) {
          point[m] = {{"mean", risk::Mean(values.at(m))}, {"std", risk::StdDev(values.at(m))}};
        }
        curve.push_back(point);
      }
      rows.push_back({{"dataset", r.dataset},      {"task", r.task->name},       {"env", r.task->env},
                      {"quality", r.quality},      {"method", r.method->name},   {"label", r.method->label},
                      {"algo", r.method->algo},    {"risk", r.risk},             {"extra", r.method->extra},
                      {"privileged", r.method->privileged}, {"seeds", r.seeds},  {"steps", r.steps},
                      {"metrics", metrics},        {"train_cpu_s", r.train_cpu_s}, {"train_wall_s", r.train_wall_s},
                      {"train_resumed_seeds", r.train_resumed_seeds},
                      {"eval_wall_s", r.eval_wall_s}, {"blas_kernel", r.blas_kernel}, {"cpu", r.cpu},
                      {"options", r.options},      {"paper", p},                 {"curve", curve}});
      if (!std::isnan(r.scale)) rows.back()["scale"] = r.scale;
      if (!r.scales.empty()) {  // the "Guidance scale" table's sources, seed by seed
        nlohmann::json scales = nlohmann::json::array();
        for (const auto& [w, point] : r.scales) {
          scales.push_back({{"scale", w}, {"seeds", point.seeds}, {"values", point.values}});
          if (!point.first_predicted.empty()) {
            scales.back()["first_decision_predicted_cvar"] = point.first_predicted;
            scales.back()["first_decision_realised_cvar"] = point.first_realised;
          }
        }
        rows.back()["guidance_scales"] = scales;
      }
      if (!r.calibration.empty()) {  // the "Why" table's sources, seed by seed
        rows.back()["calibration"] = {{"seeds", r.calibration_seeds}, {"per_seed", r.calibration}};
      }
    }
    return {{"cells_finished", found_},
            {"cells", cells_.size()},
            {"protocol",
             {{"episodes", spec_.protocol.episodes},
              {"eval_seed", spec_.protocol.eval_seed},
              {"risks", spec_.protocol.risks},
              {"curve", spec_.protocol.curve},
              {"calibration", spec_.protocol.calibration},
              {"guidance_scales", spec_.protocol.guidance_scales},
              {"checkpoint", "final"}}},
            {"rows", rows}};
  }

  std::string Csv() const {
    std::string csv = "dataset,task,env,quality,method,algo,risk,seeds,metric,mean,std,paper_mean,paper_std\n";
    for (const Row& r : rows_) {
      const auto paper = eval::PaperResultFor(r.method->algo, r.task->env, IsNavigation(r.task->env) ? "" : r.quality);
      for (const std::string& m : kMetrics) {
        std::optional<eval::PaperNumber> n;
        if (paper && !r.method->extra && !r.method->privileged) {
          n = m == "violations" ? std::nullopt : PaperMetric(*paper, m);
        }
        csv += fmt::format("{},{},{},{},{},{},{},{},{},{:.6g},{:.6g},{},{}\n", r.dataset, r.task->name, r.task->env,
                           r.quality, r.method->name, r.method->algo, r.risk, r.seeds.size(), m, r.Mean(m), r.Std(m),
                           n ? fmt::format("{:.6g}", n->mean) : "", n ? fmt::format("{:.6g}", n->std) : "");
      }
    }
    return csv;
  }

  fs::path out_;
  SuiteSpec spec_;
  std::vector<SuiteCell> cells_;
  std::vector<Row> rows_;
  std::map<std::string, nlohmann::json> data_;  // dataset id → a cell's dataset.json
  int found_ = 0;
};

}  // namespace

SuiteReportFiles WriteSuiteReport(const fs::path& out) { return Report(out).Write(); }

}  // namespace rsd::suite
