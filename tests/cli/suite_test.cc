// `rsd suite`: the suite file's checks and expansion, and the real runner on a tiny suite.
//
// Properties:
//   - a suite file's mistakes are errors that name the key or value (never a silent default);
//   - cells expand as methods × tasks × qualities × seeds, in the file's row order, with per-task
//     seeds and per-method step budgets;
//   - `rsd suite run` trains and evaluates every cell, and the report's numbers are exactly the mean
//     and std over the cells' own evaluation files;
//   - a rerun recomputes nothing; a half-trained cell resumes and ends with the same evaluation as
//     an uninterrupted one (its cost, the last run's only, is left out of the cost columns); a
//     second runner on the same folder is refused; a SIGKILLed runner leaves no child process
//     behind; a failing cell is reported with its log while the others finish;
//   - `rsd suite export` copies the finished cells' records without weights or logs, and the
//     exported folder tabulates to the same rows; exports merge (finished cells kept), and a folder
//     of another suite file is refused without a write;
//   - a selection (--methods, --seeds) runs only its cells into the whole suite's folder;
//   - the critic's calibration, asked for after cells finished, is added to them without changing
//     their evaluations, and reaches the report and an earlier export;
//   - a models_from row trains nothing: it waits for the named row's models, evaluates them under
//     its own eval_args into its own cell (the same eval_args give the named row's figures to the
//     digit), its cost column names the shared models, and it is refused where those models will
//     not exist (not selected, or a row that trains none); guidance scales pass it by when it sets
//     its own --scale;
//   - guidance scales, asked for after cells finished, evaluate each finished RS-Diffuser cell at
//     every scale (w = 0 unguided) into eval/scale_<w>/ without changing its table evaluation, and
//     the report's guidance-scale table is the mean over those files beside the preset's scale.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "rsd/core/atomic_file.h"
#include "rsd/core/error.h"
#include "rsd/risk/return_metrics.h"
#include "rsd/suite/suite_spec.h"
#include "cli/rsd_process.h"
#include "test_util.h"

namespace rsd {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string ErrorOf(const std::string& toml) {
  try {
    suite::ParseSuite(toml, "test.toml");
  } catch (const Error& e) {
    return e.message();
  }
  return "";
}

const char* kMinimal = R"(
[tasks.pointmass]
env = "risky-pointmass"
steps = 10
[methods.cql]
config = "c.toml"
)";

TEST(SuiteSpec, MistakesAreErrorsThatNameTheKey) {
  EXPECT_EQ(ErrorOf(kMinimal), "");
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "[protocol]\nepisode = 5\n").find("unknown key 'episode'"), std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "[methods.x]\nalgo = \"cq\"\nconfig = \"c\"\n").find("algo 'cq' is not one of"),
            std::string::npos);
  EXPECT_NE(ErrorOf("[tasks.h]\nenv = \"risky-hopper\"\nqualities = [\"good\"]\nsteps = 1\n[methods.cql]\nconfig = \"c\"\n")
                .find("quality 'good'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("[tasks.p]\nenv = \"risky-pointmass\"\nqualities = [\"medium\"]\nsteps = 1\n[methods.cql]\nconfig = \"c\"\n")
                .find("one dataset recipe"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "[protocol]\nrisks = [\"cvar:7\"]\n"), "");
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "[protocol]\nguidance_scales = [3, -1]\n").find("≥ 0"), std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "[protocol]\nguidance_scales = [3, 3]\n").find("twice"), std::string::npos);
  EXPECT_EQ(suite::ParseSuite(std::string(kMinimal) + "[protocol]\nguidance_scales = [0, 2.5]\n", "t").protocol
                .guidance_scales, (std::vector<double>{0.0, 2.5}));
  EXPECT_NE(ErrorOf("[tasks.p]\nenv = \"risky-pointmass\"\n[methods.cql]\nconfig = \"c\"\n").find("'steps' is required"),
            std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "[suite]\nseeds = [1, 1]\n").find("twice"), std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "[methods.y]\nconfig = \"c\"\nalgo = \"cql\"\neval_args = [\"--episodes\", \"3\"]\n")
                .find("protocol sets it"),
            std::string::npos);
  EXPECT_NE(ErrorOf("[tasks.p\n").find("not valid TOML"), std::string::npos);
  EXPECT_NE(ErrorOf(std::string(kMinimal) + "[protocol]\ncurve = [1.5]\n").find("fraction"), std::string::npos);
}

// A models_from row takes the named row's preset, training settings and budgets; mistakes name it.
TEST(SuiteSpec, ModelsFromRowsShareTheNamedRowsTrainingAndMistakesNameIt) {
  const std::string base = R"(
[tasks.pointmass]
env = "risky-pointmass"
steps = 10
[methods.rs-diffuser]
config = "c.toml"
train_set = ["model.critic_time_power=3"]
steps = { pointmass = 20 }
)";
  const suite::SuiteSpec spec = suite::ParseSuite(base + R"(
[methods.rms]
algo = "rs-diffuser"
models_from = "rs-diffuser"
eval_args = ["--guide-norm", "rms", "--scale", "0.1"]
)", "t");
  const std::vector<suite::SuiteCell> cells = suite::SuiteCells(spec);
  ASSERT_EQ(cells.size(), 2U);
  EXPECT_EQ(cells[0].models_cell_id, "");
  EXPECT_EQ(cells[1].id, "pointmass-buffer/rms/s0");
  EXPECT_EQ(cells[1].models_cell_id, "pointmass-buffer/rs-diffuser/s0");
  EXPECT_EQ(cells[1].config, "c.toml");
  EXPECT_EQ(cells[1].steps, 20);
  EXPECT_EQ(spec.methods[1].train_set, spec.methods[0].train_set);
  EXPECT_NE(ErrorOf(base + "[methods.rms]\nalgo = \"rs-diffuser\"\nmodels_from = \"rs-difuser\"\n")
                .find("must name a row that trains its own models: one of rs-diffuser"),
            std::string::npos);
  EXPECT_NE(ErrorOf(base + "[methods.rms]\nalgo = \"rs-diffuser\"\nmodels_from = \"rs-diffuser\"\n"
                           "[methods.rms2]\nalgo = \"rs-diffuser\"\nmodels_from = \"rms\"\n")
                .find("must name a row that trains its own models"),
            std::string::npos);
  EXPECT_NE(ErrorOf(base + "[methods.rms]\nalgo = \"rs-diffuser\"\nmodels_from = \"rs-diffuser\"\nconfig = \"c.toml\"\n")
                .find("takes that row's config, train_set and steps"),
            std::string::npos);
  EXPECT_NE(ErrorOf(base + "[methods.cql]\nmodels_from = \"rs-diffuser\"\n").find("set algo = \"rs-diffuser\""),
            std::string::npos);
  EXPECT_NE(ErrorOf(base + "[methods.rms]\nalgo = \"rs-diffuser\"\nmodels_from = \"rs-diffuser\"\n"
                           "eval_args = [\"--out\", \"x\"]\n")
                .find("protocol sets it"),
            std::string::npos);
}

TEST(SuiteSpec, CellsAreMethodsByDatasetsBySeedsInFileOrder) {
  const suite::SuiteSpec spec = suite::ParseSuite(R"(
[suite]
seeds = [0, 1]
[tasks.pointmass]
env = "risky-pointmass"
steps = 100
[tasks.hopper]
env = "risky-hopper"
qualities = ["medium", "mixed"]
steps = 500
seeds = [0]
[methods.udac]
config = "configs/baselines/udac_{task}_cpu.toml"
steps = { hopper = 50 }
[methods.cql]
config = "configs/baselines/cql_{task}_cpu.toml"
)", "test.toml");
  ASSERT_EQ(spec.methods.size(), 2U);
  EXPECT_EQ(spec.methods[0].name, "udac");  // file order, not alphabetical
  const std::vector<suite::SuiteCell> cells = suite::SuiteCells(spec);
  // pointmass: 2 methods × 2 seeds; hopper: 2 methods × 2 qualities × 1 seed.
  ASSERT_EQ(cells.size(), 8U);
  EXPECT_EQ(cells[0].id, "pointmass-buffer/udac/s0");
  EXPECT_EQ(cells[0].steps, 100);
  EXPECT_EQ(cells[2].id, "hopper-medium/udac/s0");
  EXPECT_EQ(cells[2].steps, 50);  // the method's own budget for hopper
  EXPECT_EQ(cells[3].steps, 500);
  EXPECT_EQ(cells[3].config, "configs/baselines/cql_hopper_cpu.toml");
  EXPECT_EQ(cells.back().id, "pointmass-buffer/cql/s1");
  // Learning-curve points: the saved checkpoint nearest the fraction, never the final one.
  EXPECT_EQ(suite::NearestCheckpoint({1000, 2000, 3000, 4000}, 0.5, 4000), 2000);
  EXPECT_EQ(suite::NearestCheckpoint({1000, 3000, 4000}, 0.6, 4000), 3000);
  EXPECT_EQ(suite::NearestCheckpoint({4000}, 0.9, 4000), -1);
  const std::vector<suite::SuiteDataset> data = suite::SuiteDatasets(spec, "out");
  ASSERT_EQ(data.size(), 3U);
  EXPECT_EQ(data[2].path, fs::path("out/data/hopper-mixed.h5"));
}

// Every shipped suite parses, and every preset and collection config it names exists.
TEST(SuiteSpec, ShippedSuitesNameExistingPresets) {
  int suites = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(RSD_SOURCE_DIR) / "configs/suites")) {
    if (entry.path().extension() != ".toml") continue;
    SCOPED_TRACE(entry.path().string());
    ++suites;
    const suite::SuiteSpec spec = suite::LoadSuite(entry.path());
    for (const suite::SuiteCell& c : suite::SuiteCells(spec)) {
      EXPECT_TRUE(fs::exists(fs::path(RSD_SOURCE_DIR) / c.config)) << c.id << ": " << c.config;
    }
    for (const suite::SuiteTask& t : spec.tasks) {
      EXPECT_TRUE(t.collect_config.empty() || fs::exists(fs::path(RSD_SOURCE_DIR) / t.collect_config)) << t.name;
    }
  }
  EXPECT_GE(suites, 4);
}

using testing::SpawnRsd;

int RunRsd(const std::string& arguments, const fs::path& log) { return testing::WaitForRsd(SpawnRsd(arguments, log)); }

// Processes other than this test whose command line mentions `text`.
int ProcessesMentioning(const std::string& text) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos || std::stoi(name) == getpid()) continue;
    std::ifstream in(entry.path() / "cmdline");
    std::string cmdline((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (cmdline.find(text) != std::string::npos && cmdline.find("suite_test") == std::string::npos) ++n;
  }
  return n;
}

// A tiny RS-Diffuser row (the paper's inference: one guided plan) for the suites below.
std::string TinyRsDiffuserMethod() {
  return fmt::format(R"(
[methods.rs-diffuser]
label = "RS-Diffuser"
config = "{}/configs/{{task}}_cpu.toml"
train_set = ["train.batch=8", "model.horizon=4", "model.planner_d_model=16", "model.critic_d_model=16",
             "train.checkpoint_every=2", "model.ranking_critic=none"]
eval_args = ["--steps", "2", "--candidates", "1"]
)", RSD_SOURCE_DIR);
}

// A tiny suite: CQL and RS-Diffuser, two seeds, a few steps, on `data` (collected when empty).
std::string TinySuite(const std::string& data, int cql_steps = 4, const std::string& cql_extra = "") {
  std::string toml = R"(
[suite]
seeds = [0, 1]
[protocol]
episodes = 3
risks = ["cvar:0.1", "mean", "upper:0.1"]
curve = [0.5]
[tasks.pointmass]
env = "risky-pointmass"
steps = 4
collect_set = ["collect.total_steps=300", "collect.random_steps=200", "sac.hidden=32", "sac.batch=32"]
)";
  if (!data.empty()) toml += "data = { buffer = \"" + data + "\" }\n";
  toml += fmt::format(R"(
[methods.cql]
label = "CQL"
config = "{}/configs/baselines/cql_{{task}}_cpu.toml"
train_set = ["cql.hidden=16", "train.batch=16", "train.checkpoint_every=2"{}]
steps = {{ pointmass = {} }}
)", RSD_SOURCE_DIR, cql_extra, cql_steps);
  return toml + TinyRsDiffuserMethod();
}

nlohmann::json ReadJson(const fs::path& path) { return nlohmann::json::parse(core::ReadFile(path)); }

// Two seeds of 2 steps, 2 episodes, on `data`; the [methods.*] tables follow.
std::string TwoStepSuite(const fs::path& data) {
  return fmt::format(R"(
[suite]
seeds = [0, 1]
[protocol]
episodes = 2
[tasks.pointmass]
env = "risky-pointmass"
steps = 2
data = {{ buffer = "{}" }}
)", data.string());
}

TEST(SuiteRun, TablesAreTheCellsMeansRerunsRecomputeNothingAndHalfTrainedCellsResume) {
  testing::TempDir dir;
  const fs::path a = dir / "a";
  core::WriteFileAtomic(dir / "tiny.toml", TinySuite(""));
  ASSERT_EQ(RunRsd("suite run " + (dir / "tiny.toml").string() + " --out " + a.string() + " --jobs 2", dir / "a.log"), 0)
      << core::ReadFile(dir / "a.log");
  for (const char* cell : {"cql/s0", "cql/s1", "rs-diffuser/s0", "rs-diffuser/s1"}) {
    ASSERT_TRUE(fs::exists(a / "cells/pointmass-buffer" / cell / "cell.json")) << cell;
  }
  // Every row of tables.json: mean and std over the two cells' own per-seed values.
  const nlohmann::json tables = ReadJson(a / "tables.json");
  ASSERT_EQ(tables.at("rows").size(), 4U);  // CQL at its risk, RS-Diffuser at three
  for (const nlohmann::json& row : tables.at("rows")) {
    EXPECT_EQ(row.at("seeds"), nlohmann::json({0, 1}));
    const std::string stem = row.at("risk").get<std::string>() == "cvar:0.1"    ? "cvar_0.1"
                             : row.at("risk").get<std::string>() == "upper:0.1" ? "upper_0.1"
                                                                                 : "mean";
    for (const char* metric : {"mean", "cvar_0.1", "violations"}) {
      std::vector<double> values;
      for (int seed : {0, 1}) {
        const fs::path e = a / "cells/pointmass-buffer" / row.at("method").get<std::string>() /
                           fmt::format("s{}", seed) / "eval" / (stem + ".json");
        values.push_back(ReadJson(e).at("per_seed").at(0).at(metric).get<double>());
      }
      EXPECT_DOUBLE_EQ(row.at("metrics").at(metric).at("mean").get<double>(), risk::Mean(values)) << metric;
      EXPECT_DOUBLE_EQ(row.at("metrics").at(metric).at("std").get<double>(), risk::StdDev(values)) << metric;
    }
  }
  const std::string md = core::ReadFile(a / "tables.md");
  EXPECT_NE(md.find("## Table 2: risky-pointmass"), std::string::npos) << md;
  EXPECT_NE(md.find("| CQL | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("(−7.5 ± 2.0)"), std::string::npos) << md;  // the paper's CQL mean beside ours
  EXPECT_NE(md.find("## Table 3: RS-Diffuser risk sweep"), std::string::npos) << md;
  // The standing sentence puts CQL on the side of RS-Diffuser's `cvar:0.1` row its CVaR_0.1 is on,
  // and the sweep counts the seeds whose own three rows are ordered, from the same per-seed values.
  std::map<std::string, nlohmann::json> by_risk;
  double cql_cvar = 0;
  for (const nlohmann::json& row : tables.at("rows")) {
    if (row.at("method") == "cql") cql_cvar = row.at("metrics").at("cvar_0.1").at("mean").get<double>();
    if (row.at("method") == "rs-diffuser") by_risk[row.at("risk").get<std::string>()] = row.at("metrics");
  }
  const double ours_cvar = by_risk.at("cvar:0.1").at("cvar_0.1").at("mean").get<double>();
  EXPECT_NE(md.find(cql_cvar > ours_cvar ? "behind CQL (" : "behind none;"), std::string::npos) << md;
  EXPECT_NE(md.find(cql_cvar > ours_cvar ? "ahead of none." : "ahead of CQL ("), std::string::npos) << md;
  int cvar_ordered = 0, violations_ordered = 0;
  for (size_t seed = 0; seed < 2; ++seed) {
    const auto at = [&](const char* risk, const char* metric) {
      return by_risk.at(risk).at(metric).at("per_seed").at(seed).get<double>();
    };
    cvar_ordered += at("cvar:0.1", "cvar_0.1") >= at("mean", "cvar_0.1") &&
                    at("mean", "cvar_0.1") >= at("upper:0.1", "cvar_0.1");
    violations_ordered += at("cvar:0.1", "violations") <= at("mean", "violations") &&
                          at("mean", "violations") <= at("upper:0.1", "violations");
  }
  EXPECT_NE(md.find(fmt::format("Seed by seed: CVaR_0.1 ordered in {} of 2, violations in {} of 2.", cvar_ordered,
                                violations_ordered)),
            std::string::npos) << md;
  EXPECT_TRUE(fs::exists(a / "tables.csv"));
  // The learning-curve point: the checkpoint at half the budget, evaluated into its own folder.
  EXPECT_TRUE(fs::exists(a / "cells/pointmass-buffer/rs-diffuser/s1/eval/step_00000002/cvar_0.1.json"));
  EXPECT_NE(md.find("## Learning curves: pointmass-buffer"), std::string::npos) << md;
  EXPECT_EQ(tables.at("rows").at(0).at("curve").at(0).at("seeds").get<int>(), 2);

  // Exported without weights (the records a docs folder commits), the folder tabulates to the same
  // rows, learning curves included; a second export copies nothing; a removed cell is copied back.
  const fs::path e = dir / "exported";
  ASSERT_EQ(RunRsd("suite export " + a.string() + " " + e.string(), dir / "e.log"), 0) << core::ReadFile(dir / "e.log");
  EXPECT_NE(core::ReadFile(dir / "e.log").find("4 cells copied, 0 already there"), std::string::npos)
      << core::ReadFile(dir / "e.log");
  for (const auto& entry : fs::recursive_directory_iterator(e)) {
    const std::string name = entry.path().filename().string();
    EXPECT_NE(entry.path().extension(), ".pt") << entry.path();
    EXPECT_NE(name.rfind("seed_", 0), 0U) << entry.path();
    EXPECT_NE(entry.path().extension(), ".log") << entry.path();
  }
  EXPECT_TRUE(fs::exists(e / "presets"));
  EXPECT_EQ(ReadJson(e / "tables.json").at("rows"), tables.at("rows"));
  // The data table names the dataset where it is, and says where it is not (an export has none).
  EXPECT_NE(md.find("`" + (a / "data/pointmass-buffer.h5").string() + "`"), std::string::npos) << md;
  EXPECT_NE(core::ReadFile(e / "tables.md").find("| pointmass-buffer | not in this folder"), std::string::npos);
  ASSERT_EQ(RunRsd("suite export " + a.string() + " " + e.string(), dir / "e2.log"), 0);
  EXPECT_NE(core::ReadFile(dir / "e2.log").find("0 cells copied, 4 already there"), std::string::npos)
      << core::ReadFile(dir / "e2.log");
  fs::remove_all(e / "cells/pointmass-buffer/cql/s1");
  ASSERT_EQ(RunRsd("suite export " + a.string() + " " + e.string(), dir / "e3.log"), 0);
  EXPECT_NE(core::ReadFile(dir / "e3.log").find("1 cells copied, 3 already there"), std::string::npos)
      << core::ReadFile(dir / "e3.log");
  EXPECT_EQ(ReadJson(e / "tables.json").at("rows"), tables.at("rows"));

  // A rerun finds everything finished and touches no cell.
  const std::string cell_before = core::ReadFile(a / "cells/pointmass-buffer/cql/s1/cell.json");
  const std::string log_before = core::ReadFile(a / "cells/pointmass-buffer/cql/s1/train.log");
  ASSERT_EQ(RunRsd("suite run " + (dir / "tiny.toml").string() + " --out " + a.string(), dir / "a2.log"), 0);
  EXPECT_NE(core::ReadFile(dir / "a2.log").find("4 of 4 cells done (0 this run)"), std::string::npos)
      << core::ReadFile(dir / "a2.log");
  EXPECT_EQ(core::ReadFile(a / "cells/pointmass-buffer/cql/s1/cell.json"), cell_before);
  EXPECT_EQ(core::ReadFile(a / "cells/pointmass-buffer/cql/s1/train.log"), log_before);

  // A half-trained cell (2 of 4 steps, as a killed run leaves it) resumes to the same result.
  const fs::path b = dir / "b";
  const std::string data = (a / "data/pointmass-buffer.h5").string();
  core::WriteFileAtomic(dir / "tiny_b.toml", TinySuite(data));
  ASSERT_EQ(RunRsd("train --algo cql --data " + data + " --config " RSD_SOURCE_DIR
                "/configs/baselines/cql_pointmass_cpu.toml --out " + (b / "cells/pointmass-buffer/cql/s0").string() +
                " --seeds 0 --set train.steps=2 --set cql.hidden=16 --set train.batch=16 --set train.checkpoint_every=2",
                dir / "b0.log"), 0) << core::ReadFile(dir / "b0.log");
  ASSERT_EQ(RunRsd("suite run " + (dir / "tiny_b.toml").string() + " --out " + b.string(), dir / "b.log"), 0)
      << core::ReadFile(dir / "b.log");
  EXPECT_NE(core::ReadFile(b / "cells/pointmass-buffer/cql/s0/train.log").find("--resume"), std::string::npos);
  // The resumed cell's seconds are its last run's only: recorded as resumed, left out of the cost.
  EXPECT_EQ(ReadJson(b / "cells/pointmass-buffer/cql/s0/train.json").at("resumed_from_step").get<int>(), 2);
  EXPECT_EQ(ReadJson(b / "cells/pointmass-buffer/cql/s1/train.json").at("resumed_from_step").get<int>(), 0);
  const nlohmann::json b_tables = ReadJson(b / "tables.json");  // kept alive: a range-for over a temporary's member dangles
  for (const nlohmann::json& row : b_tables.at("rows")) {
    if (row.at("method") != "cql") continue;
    EXPECT_EQ(row.at("train_resumed_seeds"), nlohmann::json({0}));
    EXPECT_EQ(row.at("train_cpu_s").size(), 1U);
  }
  EXPECT_NE(core::ReadFile(b / "tables.md").find("(1 resumed, not counted)"), std::string::npos);
  for (const char* cell : {"cql/s0", "rs-diffuser/s1"}) {
    const std::string stem = std::string(cell).rfind("cql", 0) == 0 ? "mean" : "cvar_0.1";
    nlohmann::json ea = ReadJson(a / "cells/pointmass-buffer" / cell / "eval" / (stem + ".json")).at("per_seed").at(0);
    nlohmann::json eb = ReadJson(b / "cells/pointmass-buffer" / cell / "eval" / (stem + ".json")).at("per_seed").at(0);
    ea.erase("seconds");  // wall time, the only field allowed to differ
    eb.erase("seconds");
    EXPECT_EQ(ea, eb) << cell;
  }
  // Another suite file's cells do not merge into the export, and the refusal writes nothing.
  const fs::path exported_cell = e / "cells/pointmass-buffer/cql/s0/cell.json";
  const std::string tables_before = core::ReadFile(e / "tables.json"), cell_json_before = core::ReadFile(exported_cell);
  EXPECT_NE(RunRsd("suite export " + b.string() + " " + e.string(), dir / "e4.log"), 0);
  EXPECT_NE(core::ReadFile(dir / "e4.log").find("different suite files"), std::string::npos)
      << core::ReadFile(dir / "e4.log");
  EXPECT_EQ(core::ReadFile(e / "tables.json"), tables_before);
  EXPECT_EQ(core::ReadFile(exported_cell), cell_json_before);
}

TEST(SuiteRun, SecondRunnerIsRefusedKilledRunnerLeavesNoChildFailuresAreReported) {
  testing::TempDir dir;
  // Data first (quick), then a suite whose CQL cells take long enough to be caught running.
  ASSERT_EQ(testing::CollectTinyPointMass(dir / "pm.h5", dir / "c.log"), 0) << core::ReadFile(dir / "c.log");
  const fs::path out = dir / "k";
  core::WriteFileAtomic(dir / "slow.toml", TinySuite((dir / "pm.h5").string(), 100000));
  const pid_t runner = SpawnRsd("suite run " + (dir / "slow.toml").string() + " --out " + out.string(), dir / "k.log");
  const fs::path train_log = out / "cells/pointmass-buffer/cql/s0/train.log";
  const Clock::time_point start = Clock::now();
  while (!fs::exists(out / "cells/pointmass-buffer/cql/s0/seed_0/checkpoints/latest") &&
         Clock::now() - start < std::chrono::seconds(60)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(fs::exists(train_log)) << core::ReadFile(dir / "k.log");
  EXPECT_NE(RunRsd("suite run " + (dir / "slow.toml").string() + " --out " + out.string(), dir / "k2.log"), 0);
  EXPECT_NE(core::ReadFile(dir / "k2.log").find("another `rsd suite run` is working"), std::string::npos)
      << core::ReadFile(dir / "k2.log");
  kill(runner, SIGKILL);
  waitpid(runner, nullptr, 0);
  // Its children die with it (PR_SET_PDEATHSIG): nothing keeps writing into the folder.
  const Clock::time_point killed = Clock::now();
  while (ProcessesMentioning(out.string()) > 0 && Clock::now() - killed < std::chrono::seconds(10)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(ProcessesMentioning(out.string()), 0);

  // A cell that fails (a misspelt setting) is named with its log; the other cells still finish.
  const fs::path f = dir / "f";
  core::WriteFileAtomic(dir / "bad.toml", TinySuite((dir / "pm.h5").string(), 4, ", \"cql.hiden=3\""));
  EXPECT_NE(RunRsd("suite run " + (dir / "bad.toml").string() + " --out " + f.string(), dir / "f.log"), 0);
  const std::string log = core::ReadFile(dir / "f.log");
  EXPECT_NE(log.find("failed: train pointmass-buffer/cql/s0"), std::string::npos) << log;
  EXPECT_NE(log.find("cql.hiden"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(f / "cells/pointmass-buffer/rs-diffuser/s1/cell.json")) << log;
  EXPECT_NE(log.find("2 of 4 cells failed"), std::string::npos) << log;
}

// The presets are read once, when a results folder first runs: a preset edited afterwards (here
// with a misspelt key, which would fail any training that read it) leaves the cells trained after
// the edit with the settings of those before it, and the runner says the preset changed.
TEST(SuiteRun, PresetsAreReadOnceWhenTheFolderFirstRuns) {
  testing::TempDir dir;
  ASSERT_EQ(testing::CollectTinyPointMass(dir / "pm.h5", dir / "c.log"), 0) << core::ReadFile(dir / "c.log");
  const fs::path preset = dir / "cql_pointmass.toml";
  core::WriteFileAtomic(preset, core::ReadFile(RSD_SOURCE_DIR "/configs/baselines/cql_pointmass_cpu.toml"));
  core::WriteFileAtomic(dir / "one.toml", TwoStepSuite(dir / "pm.h5") + fmt::format(R"(
[methods.cql]
config = "{}"
train_set = ["cql.hidden=16", "train.batch=16", "train.checkpoint_every=2"]
)", preset.string()));
  const fs::path out = dir / "out";
  ASSERT_EQ(RunRsd("suite run " + (dir / "one.toml").string() + " --out " + out.string(), dir / "r1.log"), 0)
      << core::ReadFile(dir / "r1.log");
  const nlohmann::json cell = ReadJson(out / "cells/pointmass-buffer/cql/s1/cell.json");
  EXPECT_EQ(cell.at("preset").get<std::string>(), preset.string());
  const fs::path copy = cell.at("preset_copy").get<std::string>();
  EXPECT_EQ(core::ReadFile(copy), core::ReadFile(preset));
  EXPECT_EQ(copy.string().rfind((out / "presets").string(), 0), 0U) << copy;

  core::WriteFileAtomic(preset, core::ReadFile(preset) + "\n[cql]\nhiden = 3\n");
  fs::remove_all(out / "cells/pointmass-buffer/cql/s1");
  ASSERT_EQ(RunRsd("suite run " + (dir / "one.toml").string() + " --out " + out.string(), dir / "r2.log"), 0)
      << core::ReadFile(dir / "r2.log");
  const std::string log = core::ReadFile(dir / "r2.log");
  EXPECT_NE(log.find(preset.string() + " changed since this suite first ran"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(out / "cells/pointmass-buffer/cql/s1/cell.json")) << log;
  EXPECT_NE(core::ReadFile(out / "cells/pointmass-buffer/cql/s1/train.log").find(copy.string()), std::string::npos);
}

// `--methods` / `--seeds` run a part of the suite into the whole suite's folder: only the selected
// cells are trained, every preset is frozen (the other cells' too, for the run that does them), the
// report counts the whole suite, and a later run without a selection does only what is left. A
// name the suite does not have is refused, listing the names it has, before the folder is made.
TEST(SuiteRun, ASelectionRunsOnlyItsCellsAndTheRestLater) {
  testing::TempDir dir;
  ASSERT_EQ(testing::CollectTinyPointMass(dir / "pm.h5", dir / "c.log"), 0) << core::ReadFile(dir / "c.log");
  core::WriteFileAtomic(dir / "two.toml", TwoStepSuite(dir / "pm.h5") + fmt::format(R"(
[methods.cql]
config = "{}/configs/baselines/cql_{{task}}_cpu.toml"
train_set = ["cql.hidden=16", "train.batch=16", "train.checkpoint_every=2"]
[methods.owcpg]
config = "{}/configs/baselines/owcpg_{{task}}_cpu.toml"
train_set = ["owcpg.hidden=16", "train.batch=16", "train.checkpoint_every=2"]
)", RSD_SOURCE_DIR, RSD_SOURCE_DIR));
  const fs::path out = dir / "out";
  const std::string run = "suite run " + (dir / "two.toml").string() + " --out " + out.string();
  ASSERT_EQ(RunRsd(run + " --methods owcpg --seeds 1", dir / "r1.log"), 0) << core::ReadFile(dir / "r1.log");
  EXPECT_TRUE(fs::exists(out / "cells/pointmass-buffer/owcpg/s1/cell.json")) << core::ReadFile(dir / "r1.log");
  for (const char* other : {"cql/s0", "cql/s1", "owcpg/s0"}) {
    EXPECT_FALSE(fs::exists(out / "cells/pointmass-buffer" / other)) << other;
  }
  EXPECT_TRUE(fs::exists(out / ("presets" + std::string(RSD_SOURCE_DIR) + "/configs/baselines/cql_pointmass_cpu.toml")));
  EXPECT_NE(core::ReadFile(out / "tables.md").find("1 of 4 cells finished"), std::string::npos);

  // A second selection, none of whose cells has finished, estimates its time from the first's
  // cell from its first progress line on (a line every 0.1 s, so one comes before any cell ends).
  ASSERT_EQ(RunRsd(run + " --methods cql --progress-every 0.1", dir / "r2.log"), 0) << core::ReadFile(dir / "r2.log");
  const std::string r2 = core::ReadFile(dir / "r2.log");
  const size_t first_progress = r2.find("cells: ");
  ASSERT_NE(first_progress, std::string::npos) << r2;
  const std::string first_line = r2.substr(first_progress, r2.find('\n', first_progress) - first_progress);
  EXPECT_NE(first_line.find("ETA ≈"), std::string::npos) << first_line;
  EXPECT_NE(r2.find("2 of 2 cells done (2 this run)"), std::string::npos) << r2;

  ASSERT_EQ(RunRsd(run, dir / "r2b.log"), 0) << core::ReadFile(dir / "r2b.log");
  EXPECT_NE(core::ReadFile(dir / "r2b.log").find("4 of 4 cells done (1 this run)"), std::string::npos)
      << core::ReadFile(dir / "r2b.log");

  const fs::path fresh = dir / "fresh";
  EXPECT_NE(RunRsd("suite run " + (dir / "two.toml").string() + " --out " + fresh.string() + " --methods cqll",
                   dir / "r3.log"), 0);
  EXPECT_NE(core::ReadFile(dir / "r3.log").find("--methods cqll: the suite has no such method; it has: cql, owcpg"),
            std::string::npos) << core::ReadFile(dir / "r3.log");
  EXPECT_FALSE(fs::exists(fresh));
}

// `[protocol] calibration = true` checks RS-Diffuser's guiding critic on the final checkpoint. A
// suite that finished without it gets it on the next run for every cell that still has its
// weights — the evaluations repeat to the digit, the cell record keeps its costs and gains the
// check's — and the report's "Why" table is the mean over the cells' own calibration files. An
// export made before the check merges with one made after (the files differ only in that setting):
// the same training runs gain their calibration records.
TEST(SuiteRun, CalibrationChecksTheCriticOfFinishedCellsAndReachesTheReportAndTheExport) {
  testing::TempDir dir;
  ASSERT_EQ(testing::CollectTinyPointMass(dir / "pm.h5", dir / "c.log"), 0) << core::ReadFile(dir / "c.log");
  std::string plain = TwoStepSuite(dir / "pm.h5") + TinyRsDiffuserMethod();
  const size_t protocol = plain.find("[protocol]\n") + std::string("[protocol]\n").size();
  plain.insert(protocol, "risks = [\"cvar:0.1\", \"mean\"]\n");
  std::string checked = plain;
  checked.insert(protocol, "# the critic against what happened\ncalibration = true\n");
  core::WriteFileAtomic(dir / "plain.toml", plain);
  core::WriteFileAtomic(dir / "checked.toml", checked);
  const fs::path out = dir / "out", exported = dir / "exported";
  const fs::path cell = out / "cells/pointmass-buffer/rs-diffuser/s1";
  ASSERT_EQ(RunRsd("suite run " + (dir / "plain.toml").string() + " --out " + out.string(), dir / "r1.log"), 0)
      << core::ReadFile(dir / "r1.log");
  EXPECT_FALSE(fs::exists(cell / "eval/calibration"));
  EXPECT_NE(core::ReadFile(out / "tables.md").find("The suite did not check the guiding critic"), std::string::npos);
  ASSERT_EQ(RunRsd("suite export " + out.string() + " " + exported.string(), dir / "e1.log"), 0)
      << core::ReadFile(dir / "e1.log");
  const nlohmann::json eval_before = ReadJson(cell / "eval/cvar_0.1.json");
  const nlohmann::json cell_before = ReadJson(cell / "cell.json");

  ASSERT_EQ(RunRsd("suite run " + (dir / "checked.toml").string() + " --out " + out.string(), dir / "r2.log"), 0)
      << core::ReadFile(dir / "r2.log");
  const std::string r2 = core::ReadFile(dir / "r2.log");
  EXPECT_NE(r2.find("done: calibrate pointmass-buffer/rs-diffuser/s0"), std::string::npos) << r2;
  EXPECT_NE(r2.find("2 of 2 cells done (0 this run)"), std::string::npos) << r2;
  nlohmann::json eval_after = ReadJson(cell / "eval/cvar_0.1.json");
  nlohmann::json before_seed = eval_before.at("per_seed").at(0), after_seed = eval_after.at("per_seed").at(0);
  before_seed.erase("seconds");  // wall time, the only field allowed to differ
  after_seed.erase("seconds");
  EXPECT_EQ(before_seed, after_seed);
  nlohmann::json cell_after = ReadJson(cell / "cell.json");
  ASSERT_TRUE(cell_after.contains("calibration"));
  cell_after.erase("calibration");
  EXPECT_EQ(cell_after, cell_before);
  // The report's figures: mean over the two cells' own files.
  std::vector<double> coverage_error;
  for (const char* seed : {"s0", "s1"}) {
    const fs::path file = out / "cells/pointmass-buffer/rs-diffuser" / seed / "eval/calibration/cvar_0.1.json";
    ASSERT_TRUE(fs::exists(file)) << seed;
    coverage_error.push_back(ReadJson(file).at("per_seed").at(0).at("coverage_error").get<double>());
  }
  const std::string md = core::ReadFile(out / "tables.md");
  EXPECT_NE(md.find("### Why: the guiding critic against what happened on pointmass-buffer"), std::string::npos) << md;
  EXPECT_NE(md.find(fmt::format("| RS-Diffuser | `cvar:0.1` | 2 | ")), std::string::npos) << md;
  EXPECT_NE(md.find(fmt::format("| {:.3f} ± {:.3f} |", risk::Mean(coverage_error), risk::StdDev(coverage_error))),
            std::string::npos) << md;
  const nlohmann::json tables = ReadJson(out / "tables.json");
  for (const nlohmann::json& row : tables.at("rows")) {
    EXPECT_EQ(row.at("calibration").at("seeds"), nlohmann::json({0, 1})) << row.at("risk");
  }
  // Does averse guidance score the tail higher than neutral guidance on the critic's own quantiles?
  // Counted from the two seeds' first-decision predictions under each risk.
  int higher = 0;
  for (const char* seed : {"s0", "s1"}) {
    const fs::path calibration = out / "cells/pointmass-buffer/rs-diffuser" / seed / "eval/calibration";
    const auto predicted = [&](const char* stem) {
      return ReadJson(calibration / (std::string(stem) + ".json")).at("per_seed").at(0).at("first_decision")
          .at("predicted_cvar").get<double>();
    };
    higher += predicted("cvar_0.1") >= predicted("mean") ? 1 : 0;
  }
  EXPECT_NE(md.find(fmt::format("RS-Diffuser: guided by `cvar:0.1`, the first executed plan's predicted CVaR_0.1 is at "
                                "least that of the `mean`-guided plan in {} of 2 seeds", higher)),
            std::string::npos) << md;
  // Checked once: a rerun does nothing.
  ASSERT_EQ(RunRsd("suite run " + (dir / "checked.toml").string() + " --out " + out.string(), dir / "r3.log"), 0);
  EXPECT_EQ(core::ReadFile(dir / "r3.log").find("calibrate"), std::string::npos) << core::ReadFile(dir / "r3.log");

  // The earlier export (its suite file without the setting) takes the calibration of the same runs.
  ASSERT_EQ(RunRsd("suite export " + out.string() + " " + exported.string(), dir / "e2.log"), 0)
      << core::ReadFile(dir / "e2.log");
  EXPECT_NE(core::ReadFile(dir / "e2.log").find("2 already there (kept; 2 of them gained records"), std::string::npos)
      << core::ReadFile(dir / "e2.log");
  EXPECT_TRUE(fs::exists(exported / "cells/pointmass-buffer/rs-diffuser/s1/eval/calibration/cvar_0.1.json"));
  EXPECT_EQ(ReadJson(exported / "tables.json").at("rows"), tables.at("rows"));
  EXPECT_EQ(core::ReadFile(exported / "suite.toml"), checked);
}

// "−1.23 ± 0.45": the report's mean ± std over seeds of `values`.
std::string MeanStd(const std::vector<double>& values) {
  std::string text = fmt::format("{:.2f} ± {:.2f}", risk::Mean(values), risk::StdDev(values));
  if (text.rfind('-', 0) == 0) text = "−" + text.substr(1);
  return text;
}

TEST(SuiteRun, GuidanceScalesEvaluateFinishedCellsAtEachScaleAndReachTheReport) {
  testing::TempDir dir;
  ASSERT_EQ(testing::CollectTinyPointMass(dir / "pm.h5", dir / "c.log"), 0) << core::ReadFile(dir / "c.log");
  std::string plain = TwoStepSuite(dir / "pm.h5") + TinyRsDiffuserMethod();
  const size_t protocol = plain.find("[protocol]\n") + std::string("[protocol]\n").size();
  std::string scaled = plain;
  scaled.insert(protocol, "calibration = true\nguidance_scales = [0, 3]\n");
  core::WriteFileAtomic(dir / "plain.toml", plain);
  core::WriteFileAtomic(dir / "scaled.toml", scaled);
  const fs::path out = dir / "out";
  ASSERT_EQ(RunRsd("suite run " + (dir / "plain.toml").string() + " --out " + out.string(), dir / "r1.log"), 0)
      << core::ReadFile(dir / "r1.log");
  const fs::path cells = out / "cells/pointmass-buffer/rs-diffuser";
  const nlohmann::json eval_before = ReadJson(cells / "s0/eval/cvar_0.1.json");
  const nlohmann::json cell_before = ReadJson(cells / "s0/cell.json");
  EXPECT_EQ(core::ReadFile(out / "tables.md").find("### Guidance scale"), std::string::npos);

  ASSERT_EQ(RunRsd("suite run " + (dir / "scaled.toml").string() + " --out " + out.string(), dir / "r2.log"), 0)
      << core::ReadFile(dir / "r2.log");
  const std::string r2 = core::ReadFile(dir / "r2.log");
  EXPECT_NE(r2.find("done: scales pointmass-buffer/rs-diffuser/s0"), std::string::npos) << r2;
  EXPECT_NE(r2.find("2 of 2 cells done (0 this run)"), std::string::npos) << r2;
  // The table's evaluation is untouched; the record gains the diagnostics' costs only.
  nlohmann::json before_seed = eval_before.at("per_seed").at(0);
  nlohmann::json after_seed = ReadJson(cells / "s0/eval/cvar_0.1.json").at("per_seed").at(0);
  before_seed.erase("seconds");
  after_seed.erase("seconds");
  EXPECT_EQ(before_seed, after_seed);
  nlohmann::json cell_after = ReadJson(cells / "s0/cell.json");
  ASSERT_TRUE(cell_after.contains("guidance_scales"));
  cell_after.erase("guidance_scales");
  cell_after.erase("calibration");
  EXPECT_EQ(cell_after, cell_before);
  // w = 0 is the planner alone (risk none), w = 3 the first risk at that scale, each with the check.
  std::map<std::string, std::vector<double>> cvar, predicted;
  for (const char* seed : {"s0", "s1"}) {
    for (const auto& [folder, stem] : {std::pair{"scale_0", "none"}, std::pair{"scale_3", "cvar_0.1"}}) {
      const fs::path file = cells / seed / "eval" / folder / (std::string(stem) + ".json");
      ASSERT_TRUE(fs::exists(file)) << file;
      const nlohmann::json e = ReadJson(file);
      EXPECT_EQ(e.at("scale").get<double>(), std::string(folder) == "scale_0" ? 0.0 : 3.0) << file;
      cvar[folder].push_back(e.at("per_seed").at(0).at("cvar_0.1").get<double>());
      const fs::path check = cells / seed / "eval" / folder / "calibration" / (std::string(stem) + ".json");
      ASSERT_TRUE(fs::exists(check)) << check;
      predicted[folder].push_back(
          ReadJson(check).at("per_seed").at(0).at("first_decision").at("predicted_cvar").get<double>());
    }
  }
  const std::string md = core::ReadFile(out / "tables.md");
  EXPECT_NE(md.find("### Guidance scale on pointmass-buffer"), std::string::npos) << md;
  EXPECT_NE(md.find("| RS-Diffuser | 0 (no guidance) | 2 | "), std::string::npos) << md;
  EXPECT_NE(md.find("| RS-Diffuser | 3 | 2 | "), std::string::npos) << md;
  EXPECT_NE(md.find("| RS-Diffuser | 10 (preset) | 2 | "), std::string::npos) << md;
  for (const char* folder : {"scale_0", "scale_3"}) {
    EXPECT_NE(md.find(" | " + MeanStd(cvar[folder]) + " | "), std::string::npos) << folder << "\n" << md;
    EXPECT_NE(md.find("| " + MeanStd(predicted[folder]) + " / "), std::string::npos) << folder << "\n" << md;
  }
  EXPECT_NE(md.find("steps (" ), std::string::npos) << "the data's risky-region line\n" << md;
  const nlohmann::json tables = ReadJson(out / "tables.json");
  EXPECT_EQ(tables.at("protocol").at("guidance_scales"), nlohmann::json({0.0, 3.0}));
  bool found = false;
  for (const nlohmann::json& row : tables.at("rows")) {
    if (!row.contains("guidance_scales")) continue;
    found = true;
    EXPECT_EQ(row.at("guidance_scales").at(1).at("scale").get<double>(), 3.0);
    EXPECT_EQ(row.at("guidance_scales").at(1).at("values").at("cvar_0.1"), nlohmann::json(cvar["scale_3"]));
  }
  EXPECT_TRUE(found);
  // Evaluated once: a rerun does nothing.
  ASSERT_EQ(RunRsd("suite run " + (dir / "scaled.toml").string() + " --out " + out.string(), dir / "r3.log"), 0);
  EXPECT_EQ(core::ReadFile(dir / "r3.log").find("scales"), std::string::npos) << core::ReadFile(dir / "r3.log");
  // A seed without every scale (an exported cell has no weights to evaluate) leaves the preset's
  // row: it is compared over the seeds the other scales have.
  fs::remove_all(cells / "s1/eval/scale_3");
  ASSERT_EQ(RunRsd("suite report " + out.string(), dir / "r4.log"), 0) << core::ReadFile(dir / "r4.log");
  const std::string paired = core::ReadFile(out / "tables.md");
  EXPECT_NE(paired.find("| RS-Diffuser | 10 (preset) | 1 | "), std::string::npos) << paired;
  EXPECT_NE(paired.find("| RS-Diffuser | 3 | 1 | "), std::string::npos) << paired;
  EXPECT_NE(paired.find("| RS-Diffuser | 0 (no guidance) | 2 | "), std::string::npos) << paired;
}

// Rows that evaluate RS-Diffuser's trained models under other inference settings train nothing.
TEST(SuiteRun, ModelsFromRowsEvaluateTheNamedRowsModelsAndTrainNothing) {
  testing::TempDir dir;
  ASSERT_EQ(testing::CollectTinyPointMass(dir / "pm.h5", dir / "c.log"), 0) << core::ReadFile(dir / "c.log");
  std::string toml = TwoStepSuite(dir / "pm.h5") + TinyRsDiffuserMethod() + R"(
[methods.again]
algo = "rs-diffuser"
models_from = "rs-diffuser"
eval_args = ["--steps", "2", "--candidates", "1"]
extra = true
[methods.rms]
algo = "rs-diffuser"
label = "RS-Diffuser, rms guidance step"
models_from = "rs-diffuser"
eval_args = ["--steps", "2", "--candidates", "1", "--guide-norm", "rms", "--scale", "0.1"]
extra = true
)";
  const size_t protocol = toml.find("[protocol]\n") + std::string("[protocol]\n").size();
  toml.insert(protocol, "guidance_scales = [0]\n");
  core::WriteFileAtomic(dir / "shared.toml", toml);
  const fs::path out = dir / "out";
  const std::string run = "suite run " + (dir / "shared.toml").string() + " --out " + out.string();
  // Not selected and not trained: refused before anything starts.
  EXPECT_NE(RunRsd(run + " --methods rms", dir / "r0.log"), 0);
  EXPECT_NE(core::ReadFile(dir / "r0.log").find("select that row too (--methods rs-diffuser,rms)"), std::string::npos)
      << core::ReadFile(dir / "r0.log");
  EXPECT_FALSE(fs::exists(out / "cells"));

  ASSERT_EQ(RunRsd(run + " --jobs 2", dir / "r1.log"), 0) << core::ReadFile(dir / "r1.log");
  const std::string r1 = core::ReadFile(dir / "r1.log");
  EXPECT_NE(r1.find("shared: pointmass-buffer/rms/s1 evaluates the models of pointmass-buffer/rs-diffuser/s1"),
            std::string::npos) << r1;
  EXPECT_NE(r1.find("6 of 6 cells done"), std::string::npos) << r1;
  const fs::path cells = out / "cells/pointmass-buffer";
  for (const char* seed : {"s0", "s1"}) {
    SCOPED_TRACE(seed);
    EXPECT_FALSE(fs::exists(cells / "rms" / seed / fmt::format("seed_{}", seed[1]))) << "a shared row trains nothing";
    EXPECT_EQ(ReadJson(cells / "rms" / seed / "train.json").at("models_from").get<std::string>(),
              std::string("pointmass-buffer/rs-diffuser/") + seed);
    EXPECT_EQ(ReadJson(cells / "rms" / seed / "cell.json").at("models_from").get<std::string>(),
              std::string("pointmass-buffer/rs-diffuser/") + seed);
    const nlohmann::json own = ReadJson(cells / "rs-diffuser" / seed / "eval/cvar_0.1.json");
    const nlohmann::json rms = ReadJson(cells / "rms" / seed / "eval/cvar_0.1.json");
    EXPECT_EQ(own.at("guide_norm").get<std::string>(), "none");
    EXPECT_EQ(rms.at("guide_norm").get<std::string>(), "rms");
    EXPECT_EQ(rms.at("scale").get<double>(), 0.1);
    EXPECT_EQ(rms.at("checkpoint_steps"), own.at("checkpoint_steps"));
    // The same models under the same settings: the named row's figures to the digit.
    nlohmann::json a = own.at("per_seed").at(0);
    nlohmann::json b = ReadJson(cells / "again" / seed / "eval/cvar_0.1.json").at("per_seed").at(0);
    a.erase("seconds");
    b.erase("seconds");
    EXPECT_EQ(a, b);
    // The protocol's scale line is the named row's step; a row with its own --scale is not on it.
    EXPECT_TRUE(fs::exists(cells / "again" / seed / "eval/scale_0/none.json"));
    EXPECT_FALSE(fs::exists(cells / "rms" / seed / "eval/scale_0"));
  }
  const std::string md = core::ReadFile(out / "tables.md");
  EXPECT_NE(md.find("| models of RS-Diffuser |"), std::string::npos) << md;
  EXPECT_NE(md.find("RS-Diffuser, rms guidance step"), std::string::npos) << md;

  // The named row's cells without weights (as exported): the shared row is refused, saying why.
  fs::remove_all(cells / "rms");
  fs::remove_all(cells / "rs-diffuser/s0/seed_0");
  EXPECT_NE(RunRsd(run + " --methods rms", dir / "r2.log"), 0);
  EXPECT_NE(core::ReadFile(dir / "r2.log").find("keeps no weights"), std::string::npos) << core::ReadFile(dir / "r2.log");
}

}  // namespace
}  // namespace rsd
