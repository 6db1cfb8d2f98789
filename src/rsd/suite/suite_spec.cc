#include "rsd/suite/suite_spec.h"

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <set>

#include "rsd/agents/baselines/registry.h"
#include "rsd/core/atomic_file.h"
#include "rsd/core/error.h"
#include "rsd/eval/report.h"
#include "rsd/risk/risk_measure.h"

namespace fs = std::filesystem;

namespace rsd::suite {
namespace {

// Every key of `table` must be one of `allowed`: a misspelt key is an error, never ignored.
void CheckKeys(const toml::table& table, const std::string& where, const std::vector<std::string>& allowed) {
  for (const auto& [key, value] : table) {
    const std::string name(key.str());
    RSD_CHECK(std::find(allowed.begin(), allowed.end(), name) != allowed.end(),
              "suite {}: unknown key '{}'; the keys there are: {}", where, name, fmt::join(allowed, ", "));
  }
}

const toml::table* SubTable(const toml::table& root, const std::string& key, const std::string& where) {
  const toml::node* node = root.get(key);
  if (node == nullptr) return nullptr;
  RSD_CHECK(node->is_table(), "suite {}: '{}' must be a table ([{}])", where, key, key);
  return node->as_table();
}

// A scalar of type T at `key`: `fallback` when absent (an error when `required`), an error naming
// the key and `expected` when it has another type.
template <typename T>
T Scalar(const toml::table& t, const std::string& key, const std::string& where, T fallback, bool required,
         const char* expected) {
  const toml::node* node = t.get(key);
  if (node == nullptr) {
    RSD_CHECK(!required, "suite {}: '{}' is required", where, key);
    return fallback;
  }
  const std::optional<T> value = node->value_exact<T>();
  RSD_CHECK(value.has_value(), "suite {}: '{}' must be {}", where, key, expected);
  return *value;
}

std::string String(const toml::table& t, const std::string& key, const std::string& where, const std::string& fallback,
                   bool required = false) {
  return Scalar<std::string>(t, key, where, fallback, required, "a string");
}
int64_t Integer(const toml::table& t, const std::string& key, const std::string& where, int64_t fallback,
                bool required = false) {
  return Scalar<int64_t>(t, key, where, fallback, required, "a whole number");
}
bool Boolean(const toml::table& t, const std::string& key, const std::string& where, bool fallback) {
  return Scalar<bool>(t, key, where, fallback, false, "true or false");
}

std::vector<std::string> Strings(const toml::table& t, const std::string& key, const std::string& where,
                                 const std::vector<std::string>& fallback) {
  const toml::node* node = t.get(key);
  if (node == nullptr) return fallback;
  RSD_CHECK(node->is_array(), "suite {}: '{}' must be a list of strings, e.g. [\"a\", \"b\"]", where, key);
  std::vector<std::string> out;
  for (const toml::node& item : *node->as_array()) {
    RSD_CHECK(item.is_string(), "suite {}: every entry of '{}' must be a string", where, key);
    out.push_back(item.as_string()->get());
  }
  return out;
}

// A path or a name must not escape its folder or contain characters that break file names.
void CheckName(const std::string& name, const std::string& what) {
  RSD_CHECK(!name.empty() && name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_-") == std::string::npos,
            "suite: {} '{}' must be a non-empty name of lowercase letters, digits, '-' and '_'", what, name);
}

// A list of distinct training seeds, e.g. [0, 1, 2].
std::vector<int64_t> Seeds(const toml::table& t, const std::string& where) {
  std::vector<int64_t> seeds;
  if (const toml::node* node = t.get("seeds")) {
    RSD_CHECK(node->is_array(), "suite {}: seeds must be a list of whole numbers, e.g. [0, 1, 2]", where);
    for (const toml::node& item : *node->as_array()) {
      RSD_CHECK(item.is_integer() && item.as_integer()->get() >= 0, "suite {}: every seed must be a whole number ≥ 0",
                where);
      seeds.push_back(item.as_integer()->get());
    }
    RSD_CHECK(!seeds.empty(), "suite {}: seeds lists no seed", where);
  }
  RSD_CHECK(std::set<int64_t>(seeds.begin(), seeds.end()).size() == seeds.size(), "suite {}: seeds lists a seed twice",
            where);
  return seeds;
}

SuiteTask ParseTask(const std::string& name, const toml::table& t) {
  const std::string where = fmt::format("[tasks.{}]", name);
  CheckKeys(t, where, {"env", "qualities", "steps", "seeds", "collect_config", "collect_set", "data"});
  CheckName(name, "task name");
  SuiteTask task;
  task.name = name;
  task.env = String(t, "env", where, "", true);
  const bool navigation = eval::IsNavigation(task.env);
  task.qualities = Strings(t, "qualities", where, navigation ? std::vector<std::string>{"buffer"}
                                                             : std::vector<std::string>{"medium"});
  RSD_CHECK(!task.qualities.empty(), "suite {}: 'qualities' lists no data quality", where);
  for (const std::string& q : task.qualities) {
    const bool d4rl = q == "medium" || q == "expert" || q == "mixed";
    RSD_CHECK(q == "buffer" || d4rl,
              "suite {}: quality '{}' is not one of buffer (CODAC's replay buffer), medium, expert, mixed", where, q);
    RSD_CHECK(!(navigation && d4rl), "suite {}: {} has one dataset recipe (CODAC's replay buffer); use qualities = "
              "[\"buffer\"]", where, task.env);
  }
  task.steps = Integer(t, "steps", where, 0, true);
  RSD_CHECK(task.steps >= 1, "suite {}: steps must be at least 1, got {}", where, task.steps);
  task.seeds = Seeds(t, where);
  task.collect_config = String(t, "collect_config", where, "");
  task.collect_set = Strings(t, "collect_set", where, {});
  if (const toml::table* data = SubTable(t, "data", where)) {
    for (const auto& [quality, file] : *data) {
      const std::string q(quality.str());
      RSD_CHECK(std::find(task.qualities.begin(), task.qualities.end(), q) != task.qualities.end(),
                "suite {}.data: '{}' is not among this task's qualities ({})", where, q, fmt::join(task.qualities, ", "));
      RSD_CHECK(file.is_string(), "suite {}.data.{}: must be the path of a dataset", where, q);
      task.data[q] = file.as_string()->get();
    }
  }
  return task;
}

SuiteMethod ParseMethod(const std::string& name, const toml::table& t, const std::vector<SuiteTask>& tasks) {
  const std::string where = fmt::format("[methods.{}]", name);
  CheckKeys(t, where, {"algo", "label", "config", "train_set", "eval_args", "steps", "extra", "privileged", "models_from"});
  CheckName(name, "method name");
  SuiteMethod m;
  m.name = name;
  m.algo = String(t, "algo", where, name);
  std::vector<std::string> algos = agents::baselines::BaselineNames();
  algos.insert(algos.begin(), "rs-diffuser");
  RSD_CHECK(std::find(algos.begin(), algos.end(), m.algo) != algos.end(),
            "suite {}: algo '{}' is not one of {} (set `algo` when the row's name is not an algorithm)", where,
            m.algo, fmt::join(algos, ", "));
  m.label = String(t, "label", where, name);
  m.models_from = String(t, "models_from", where, "");
  // A row that evaluates another row's models takes that row's preset and training (ResolveModelsFrom).
  m.config = String(t, "config", where, "", m.models_from.empty());
  RSD_CHECK(m.models_from.empty() || (!t.contains("config") && !t.contains("train_set") && !t.contains("steps")),
            "suite {}: a row with models_from = \"{}\" evaluates that row's trained models, so it takes that row's "
            "config, train_set and steps; remove them here (its own settings are eval_args)",
            where, m.models_from);
  m.train_set = Strings(t, "train_set", where, {});
  m.eval_args = Strings(t, "eval_args", where, {});
  m.extra = Boolean(t, "extra", where, false);
  m.privileged = Boolean(t, "privileged", where, false);
  if (const toml::table* steps = SubTable(t, "steps", where)) {
    for (const auto& [task, value] : *steps) {
      const std::string task_name(task.str());
      RSD_CHECK(std::any_of(tasks.begin(), tasks.end(), [&](const SuiteTask& x) { return x.name == task_name; }),
                "suite {}.steps: '{}' is not a task of this suite", where, task_name);
      RSD_CHECK(value.is_integer() && value.as_integer()->get() >= 1,
                "suite {}.steps.{}: must be a whole number of gradient steps ≥ 1", where, task_name);
      m.steps[task_name] = value.as_integer()->get();
    }
  }
  for (const std::string& arg : m.eval_args) {
    RSD_CHECK(arg != "--run" && arg != "--env" && arg != "--episodes" && arg != "--eval-seed" && arg != "--out" &&
                  arg != "--checkpoint",
              "suite {}: eval_args may not set {}: the suite's protocol sets it for every method", where, arg);
  }
  return m;
}

// Rows with models_from take the named row's preset, training settings and budgets; the named row
// must exist, train its own models and run the same algorithm.
void ResolveModelsFrom(std::vector<SuiteMethod>& methods) {
  for (SuiteMethod& m : methods) {
    if (m.models_from.empty()) continue;
    const auto source = std::find_if(methods.begin(), methods.end(),
                                     [&](const SuiteMethod& x) { return x.name == m.models_from; });
    std::vector<std::string> trained;
    for (const SuiteMethod& x : methods) {
      if (x.models_from.empty() && x.name != m.name) trained.push_back(x.name);
    }
    RSD_CHECK(source != methods.end() && source->models_from.empty(),
              "suite [methods.{}]: models_from = \"{}\" must name a row that trains its own models: one of {}",
              m.name, m.models_from, fmt::join(trained, ", "));
    RSD_CHECK(source->algo == m.algo,
              "suite [methods.{}]: models_from = \"{}\" names a {} row, but this row's algo is {}; set algo = \"{}\"",
              m.name, m.models_from, source->algo, m.algo, source->algo);
    m.config = source->config;
    m.train_set = source->train_set;
    m.steps = source->steps;
  }
}

// A table's entries in the order the file writes them (toml++ keeps keys sorted): the tables'
// rows follow the suite file.
std::vector<std::pair<std::string, const toml::node*>> InFileOrder(const toml::table& table) {
  std::vector<std::pair<std::string, const toml::node*>> entries;
  for (const auto& [key, node] : table) entries.emplace_back(std::string(key.str()), &node);
  std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
    return a.second->source().begin.line < b.second->source().begin.line;
  });
  return entries;
}

}  // namespace

std::string GuidanceScaleDir(double w) { return fmt::format("scale_{:g}", w); }
std::string GuidanceScaleRisk(double w, const std::string& first_risk) { return w == 0 ? "none" : first_risk; }

std::string ResolveTaskPattern(const std::string& pattern, const std::string& task) {
  std::string out = pattern;
  for (size_t at = out.find("{task}"); at != std::string::npos; at = out.find("{task}", at + task.size())) {
    out.replace(at, 6, task);
  }
  return out;
}

SuiteSpec ParseSuite(const std::string& toml_text, const std::string& source_name) {
  toml::table root;
  try {
    root = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& e) {
    RSD_CHECK(false, "{}: not valid TOML: {} (line {})", source_name, e.description(), e.source().begin.line);
  }
  CheckKeys(root, "file", {"suite", "protocol", "tasks", "methods"});
  SuiteSpec spec;
  if (const toml::table* s = SubTable(root, "suite", "file")) {
    CheckKeys(*s, "[suite]", {"description", "seeds"});
    spec.description = String(*s, "description", "[suite]", "");
    spec.seeds = Seeds(*s, "[suite]");
  }
  if (spec.seeds.empty()) spec.seeds = {0};
  if (const toml::table* p = SubTable(root, "protocol", "file")) {
    CheckKeys(*p, "[protocol]", {"episodes", "eval_seed", "risks", "curve", "calibration", "guidance_scales"});
    spec.protocol.episodes = static_cast<int>(Integer(*p, "episodes", "[protocol]", 100));
    RSD_CHECK(spec.protocol.episodes >= 1, "suite [protocol]: episodes must be at least 1");
    const int64_t eval_seed = Integer(*p, "eval_seed", "[protocol]", 1000);
    RSD_CHECK(eval_seed >= 0, "suite [protocol]: eval_seed must be ≥ 0");
    spec.protocol.eval_seed = static_cast<uint64_t>(eval_seed);
    spec.protocol.risks = Strings(*p, "risks", "[protocol]", spec.protocol.risks);
    spec.protocol.calibration = Boolean(*p, "calibration", "[protocol]", false);
    RSD_CHECK(!spec.protocol.risks.empty(), "suite [protocol]: risks lists no risk (e.g. [\"cvar:0.1\"])");
    for (const std::string& r : spec.protocol.risks) risk::ParseRisk(r);  // a bad spec fails before any work
    if (const toml::node* curve = p->get("curve")) {
      RSD_CHECK(curve->is_array(), "suite [protocol]: curve must be a list of budget fractions, e.g. [0.25, 0.5, 0.75]");
      for (const toml::node& item : *curve->as_array()) {
        const std::optional<double> f = item.value<double>();
        RSD_CHECK(f && *f > 0 && *f < 1, "suite [protocol]: every curve point must be a fraction between 0 and 1 "
                  "(the final checkpoint is always evaluated)");
        spec.protocol.curve.push_back(*f);
      }
    }
    if (const toml::node* scales = p->get("guidance_scales")) {
      RSD_CHECK(scales->is_array(), "suite [protocol]: guidance_scales must be a list of scales w ≥ 0, e.g. [0, 3, 30]");
      for (const toml::node& item : *scales->as_array()) {
        const std::optional<double> w = item.value<double>();  // integers convert
        RSD_CHECK(w && std::isfinite(*w) && *w >= 0,
                  "suite [protocol]: every guidance scale must be a number ≥ 0 (0: unguided plans), e.g. [0, 3, 30]");
        RSD_CHECK(std::find(spec.protocol.guidance_scales.begin(), spec.protocol.guidance_scales.end(), *w) ==
                      spec.protocol.guidance_scales.end(),
                  "suite [protocol]: guidance scale {} is listed twice", *w);
        spec.protocol.guidance_scales.push_back(*w);
      }
    }
  }
  const toml::table* tasks = SubTable(root, "tasks", "file");
  RSD_CHECK(tasks != nullptr && !tasks->empty(), "{}: the suite has no [tasks.<name>] table", source_name);
  for (const auto& [name, node] : InFileOrder(*tasks)) {
    RSD_CHECK(node->is_table(), "suite [tasks]: '{}' must be a table ([tasks.{}])", name, name);
    spec.tasks.push_back(ParseTask(name, *node->as_table()));
  }
  const toml::table* methods = SubTable(root, "methods", "file");
  RSD_CHECK(methods != nullptr && !methods->empty(), "{}: the suite has no [methods.<name>] table", source_name);
  for (const auto& [name, node] : InFileOrder(*methods)) {
    RSD_CHECK(node->is_table(), "suite [methods]: '{}' must be a table ([methods.{}])", name, name);
    spec.methods.push_back(ParseMethod(name, *node->as_table(), spec.tasks));
  }
  ResolveModelsFrom(spec.methods);
  return spec;
}

namespace {

template <class T>
bool Selected(const std::vector<T>& wanted, const T& value) {
  return wanted.empty() || std::find(wanted.begin(), wanted.end(), value) != wanted.end();
}

// Every wanted value must be one the suite has: `what` names the flag in the error.
template <class T>
void CheckKnown(const std::vector<T>& wanted, const std::vector<T>& known, const std::string& what) {
  for (const T& w : wanted) {
    if (std::find(known.begin(), known.end(), w) != known.end()) continue;
    std::string list;
    for (const T& k : known) list += (list.empty() ? "" : ", ") + fmt::format("{}", k);
    RSD_FAIL("--{} {}: the suite has no such {}; it has: {}", what, w, what.substr(0, what.size() - 1), list);
  }
}

}  // namespace

std::vector<SuiteCell> SelectCells(const SuiteSpec& spec, const CellSelection& selection) {
  const std::vector<SuiteCell> all = SuiteCells(spec);
  std::vector<std::string> methods, tasks, qualities;
  std::vector<int64_t> seeds;
  for (const SuiteMethod& m : spec.methods) methods.push_back(m.name);
  for (const SuiteTask& t : spec.tasks) tasks.push_back(t.name);
  for (const SuiteCell& c : all) {
    if (std::find(qualities.begin(), qualities.end(), c.quality) == qualities.end()) qualities.push_back(c.quality);
    if (std::find(seeds.begin(), seeds.end(), c.seed) == seeds.end()) seeds.push_back(c.seed);
  }
  CheckKnown(selection.methods, methods, "methods");
  CheckKnown(selection.tasks, tasks, "tasks");
  CheckKnown(selection.qualities, qualities, "qualities");
  CheckKnown(selection.seeds, seeds, "seeds");
  std::vector<SuiteCell> cells;
  for (const SuiteCell& c : all) {
    if (Selected(selection.methods, c.method->name) && Selected(selection.tasks, c.task->name) &&
        Selected(selection.qualities, c.quality) && Selected(selection.seeds, c.seed)) {
      cells.push_back(c);
    }
  }
  RSD_CHECK(!cells.empty(), "the selection (--methods / --tasks / --qualities / --seeds) names no cell of the suite: "
            "each name exists, but no cell has all of them (e.g. a seed a task does not run)");
  return cells;
}

int64_t NearestCheckpoint(const std::vector<int64_t>& saved, double fraction, int64_t steps) {
  const double target = fraction * static_cast<double>(steps);
  int64_t best = -1;
  for (int64_t s : saved) {
    if (s >= steps) continue;
    if (best < 0 || std::abs(static_cast<double>(s) - target) < std::abs(static_cast<double>(best) - target)) best = s;
  }
  return best;
}

SuiteSpec LoadSuite(const fs::path& path) {
  RSD_CHECK(fs::exists(path), "suite file {} does not exist (the shipped suites are in configs/suites/)",
            path.string());
  return ParseSuite(core::ReadFile(path), path.string());
}

std::vector<SuiteDataset> SuiteDatasets(const SuiteSpec& spec, const fs::path& out) {
  std::vector<SuiteDataset> datasets;
  for (const SuiteTask& task : spec.tasks) {
    for (const std::string& quality : task.qualities) {
      SuiteDataset d;
      d.id = task.name + "-" + quality;
      d.task = &task;
      d.quality = quality;
      const auto given = task.data.find(quality);
      d.given = given != task.data.end();
      d.path = d.given ? fs::path(given->second) : out / "data" / (d.id + ".h5");
      datasets.push_back(d);
    }
  }
  return datasets;
}

std::vector<SuiteCell> SuiteCells(const SuiteSpec& spec) {
  std::vector<SuiteCell> cells;
  // Seed-major order: the first seed of every cell finishes before the second starts, so a suite
  // stopped early still has a result in every table cell.
  std::vector<int64_t> all_seeds = spec.seeds;
  for (const SuiteTask& task : spec.tasks) all_seeds.insert(all_seeds.end(), task.seeds.begin(), task.seeds.end());
  std::sort(all_seeds.begin(), all_seeds.end());
  all_seeds.erase(std::unique(all_seeds.begin(), all_seeds.end()), all_seeds.end());
  for (int64_t seed : all_seeds) {
    for (const SuiteTask& task : spec.tasks) {
      const std::vector<int64_t>& seeds = task.seeds.empty() ? spec.seeds : task.seeds;
      if (std::find(seeds.begin(), seeds.end(), seed) == seeds.end()) continue;
      for (const std::string& quality : task.qualities) {
        for (const SuiteMethod& method : spec.methods) {
          SuiteCell c;
          c.task = &task;
          c.method = &method;
          c.quality = quality;
          c.seed = seed;
          const auto steps = method.steps.find(task.name);
          c.steps = steps == method.steps.end() ? task.steps : steps->second;
          c.dataset_id = task.name + "-" + quality;
          c.id = fmt::format("{}/{}/s{}", c.dataset_id, method.name, seed);
          c.config = ResolveTaskPattern(method.config, task.name);
          if (!method.models_from.empty()) c.models_cell_id = fmt::format("{}/{}/s{}", c.dataset_id, method.models_from, seed);
          cells.push_back(c);
        }
      }
    }
  }
  return cells;
}

}  // namespace rsd::suite
