// End-to-end smoke test of the `rsd` program: collect tiny data, train a few steps for two seeds,
// plan, evaluate a risk list, and check every artifact the quickstart promises.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>

#include "rsd/core/atomic_file.h"
#include "rsd/core/text.h"
#include "rsd/data/dataset_io.h"
#include "test_util.h"

namespace rsd {
namespace {

int RunRsd(const std::string& command) { return std::system((command + " > /dev/null 2>&1").c_str()); }

// Runs a command and returns its exit status, with stdout and stderr in `output`.
int RunRsdCapturing(const std::string& command, const std::filesystem::path& log, std::string& output) {
  const int status = std::system((command + " > " + log.string() + " 2>&1").c_str());
  output = core::ReadFile(log);
  return status;
}

// The values of one named column of a CSV text (header on the first line).
std::vector<double> CsvColumn(const std::string& csv, const std::string& name) {
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  const std::vector<std::string> header = core::SplitList(line);
  const auto col = static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  std::vector<double> values;
  while (std::getline(lines, line)) {
    if (!line.empty() && col < header.size()) values.push_back(std::stod(core::SplitList(line).at(col)));
  }
  return values;
}

TEST(EndToEnd, CollectTrainPlanEvalReport) {
  testing::TempDir dir;
  const std::string rsd = RSD_BINARY;
  const std::string d = dir.path().string();
  ASSERT_EQ(RunRsd(rsd + " collect --env risky-pointmass --out " + d + "/pm.h5 --set collect.total_steps=400"
                " --set collect.random_steps=200 --set sac.hidden=32 --set sac.batch=32"), 0);
  ASSERT_EQ(RunRsd(rsd + " data info " + d + "/pm.h5"), 0);
  ASSERT_EQ(RunRsd(rsd + " train --data " + d + "/pm.h5 --config " RSD_SOURCE_DIR "/configs/pointmass_cpu.toml"
                " --out " + d + "/run --seeds 0,1 --set train.steps=3 --set train.batch=8 --set model.horizon=4"
                " --set model.planner_d_model=16 --set model.critic_d_model=16 --set train.checkpoint_every=2"
                " --set model.ranking_critic=clean"), 0);
  // Training into an existing run without --resume refuses and keeps the model.
  EXPECT_NE(RunRsd(rsd + " train --data " + d + "/pm.h5 --out " + d + "/run --seeds 0"), 0);
  ASSERT_EQ(RunRsd(rsd + " plan --run " + d + "/run --state 0.8,0.8,0.1,0.1 -n 4 --out " + d + "/plans.csv"), 0);
  // Scoring the sampled plans again gives each the critic's ρ it was printed with (the CSV keeps 6
  // significant digits of every state, hence the tolerance).
  ASSERT_EQ(RunRsd(rsd + " plan --run " + d + "/run --score " + d + "/plans.csv --out " + d + "/scored.csv"), 0);
  const std::vector<double> sampled_rho = CsvColumn(core::ReadFile(dir / "plans.csv"), "rho");
  const std::vector<double> scored_rho = CsvColumn(core::ReadFile(dir / "scored.csv"), "rho");
  ASSERT_EQ(sampled_rho.size(), 4U * 5U);  // 4 plans × 5 frames (horizon 4)
  ASSERT_EQ(scored_rho.size(), sampled_rho.size());
  for (size_t i = 0; i < sampled_rho.size(); ++i) {
    EXPECT_NEAR(scored_rho[i], sampled_rho[i], 1e-3 * (1 + std::abs(sampled_rho[i]))) << "row " << i;
  }
  // Feasibility against the data (--data): five consecutive rows of one of the data's own episodes
  // never step further than the data's largest step; a plan that jumps from (0.8, 0.8) to the goal
  // in one frame does.
  {
    const data::OfflineDataset pm = data::LoadDataset(dir / "pm.h5");
    std::string window = "plan,frame,s0,s1,s2,s3\n";
    for (const data::Episode& e : pm.Episodes()) {
      if (e.length() < 5) continue;
      for (int64_t f = 0; f < 5; ++f) {
        const float* o = pm.Observation(e.begin + f);
        window += fmt::format("0,{},{},{},{},{}\n", f, o[0], o[1], o[2], o[3]);
      }
      break;
    }
    window += "1,0,0.8,0.8,0.1,0.1\n1,1,0.1,0.1,0.1,0.1\n1,2,0.1,0.1,0.1,0.1\n1,3,0.1,0.1,0.1,0.1\n1,4,0.1,0.1,0.1,0.1\n";
    core::WriteFileAtomic(dir / "feasibility.csv", window);
    ASSERT_EQ(RunRsd(rsd + " plan --run " + d + "/run --score " + d + "/feasibility.csv --data " + d + "/pm.h5 --summary " +
                     d + "/feasibility.json"), 0);
    const nlohmann::json f = nlohmann::json::parse(core::ReadFile(dir / "feasibility.json"));
    EXPECT_DOUBLE_EQ(f.at("plans_beyond_data").get<double>(), 0.5) << f.dump();  // the jump only
    EXPECT_DOUBLE_EQ(f.at("steps_beyond_data").get<double>(), 1.0 / 8.0) << f.dump();  // 1 of 2 × 4 steps
    EXPECT_GT(f.at("largest_step").get<double>(), f.at("data_largest_step").get<double>());
  }
  core::WriteFileAtomic(dir / "short.csv", "plan,frame,s0,s1,s2,s3\n0,0,0.8,0.8,0.1,0.1\n");
  EXPECT_NE(RunRsd(rsd + " plan --run " + d + "/run --score " + d + "/short.csv"), 0);
  std::filesystem::copy(dir / "run", dir / "run_one_by_one", std::filesystem::copy_options::recursive);
  ASSERT_EQ(RunRsd(rsd + " eval --run " + d + "/run --env risky-pointmass --risk cvar:0.1,upper:0.1 --episodes 3"
                " --steps 2 --execute 2 --candidates 2 --jobs 3 --calibration"), 0);
  // The (risk, seed) evaluations side by side on three threads give the episodes of one after the
  // other on two intra-op threads, row for row (and recording the critic for --calibration changes
  // no episode).
  ASSERT_EQ(RunRsd(rsd + " eval --run " + d + "/run_one_by_one --env risky-pointmass --risk cvar:0.1,upper:0.1"
                " --episodes 3 --steps 2 --execute 2 --candidates 2 --jobs 1 --threads 2"), 0);
  for (const char* f : {"cvar_0.1_episodes.csv", "upper_0.1_episodes.csv", "none_episodes.csv"}) {
    EXPECT_EQ(core::ReadFile(dir / "run/eval" / f), core::ReadFile(dir / "run_one_by_one/eval" / f)) << f;
  }
  for (const char* f : {"run/config.toml", "run/dataset.json", "run/report.md", "run/commands.txt",
                        "run/seed_0/train_log.csv", "run/seed_1/checkpoints/latest", "run/eval/cvar_0.1.json",
                        "run/eval/none.json", "run/eval/upper_0.1_episodes.csv", "plans.csv"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  }
  const nlohmann::json e = nlohmann::json::parse(core::ReadFile(dir / "run/eval/cvar_0.1.json"));
  EXPECT_EQ(e.at("per_seed").size(), 2U);
  EXPECT_EQ(e.at("execute").get<int>(), 2);
  EXPECT_EQ(e.at("ranking_critic_kind").get<std::string>(), "ranking critic (clean plans)");
  EXPECT_EQ(e.at("aggregate").at("seeds").get<int>(), 2);
  EXPECT_TRUE(e.at("aggregate").at("cvar_0.1").at("mean").is_number());
  // --calibration: per seed, the critic's quantiles at every decision against the returns that
  // followed; every episode plans at its first step.
  const nlohmann::json cal = nlohmann::json::parse(core::ReadFile(dir / "run/eval/calibration/cvar_0.1.json"));
  ASSERT_EQ(cal.at("per_seed").size(), 2U);
  const nlohmann::json& cal0 = cal.at("per_seed").at(0);
  EXPECT_EQ(cal0.at("first_decision").at("decisions").get<int>(), 3);
  EXPECT_GE(cal0.at("all_decisions").at("decisions").get<int>(), 3);
  EXPECT_EQ(cal0.at("coverage").size(), cal0.at("quantiles").get<size_t>());
  EXPECT_TRUE(cal.at("aggregate").at("first_decision_realised_cvar").at("mean").is_number());
  EXPECT_TRUE(std::filesystem::exists(dir / "run/eval/calibration/upper_0.1.json"));
  EXPECT_FALSE(std::filesystem::exists(dir / "run_one_by_one/eval/calibration/cvar_0.1.json"));
  // Provenance for bit-for-bit repeats: the OpenBLAS kernel set that ran (Debian's LibTorch links
  // OpenBLAS, so this is a core name such as "Haswell", never empty here).
  EXPECT_FALSE(e.at("blas_kernel").get<std::string>().empty());
  const std::string report = core::ReadFile(dir / "run/report.md");
  EXPECT_NE(report.find("| `cvar:0.1` |"), std::string::npos);
  EXPECT_NE(report.find("ddim 2 steps, 2 candidates by ranking critic (clean plans), 2 actions per plan |"), std::string::npos) << report;
  EXPECT_NE(report.find("## Commands"), std::string::npos);
  EXPECT_NE(report.find("## Critic calibration"), std::string::npos) << report;
  EXPECT_NE(report.find(" violation steps (in "), std::string::npos) << report;  // dataset.json's episode counts
  // Replay: two actions from a given start state, one CSV row per step.
  core::WriteFileAtomic(dir / "actions.csv", "dx,dy\n0.1,0.0\n0.5,-0.05\n");
  ASSERT_EQ(RunRsd(rsd + " env replay --env risky-pointmass --seed 3 --init 0.5,0.5 --actions " + d +
                   "/actions.csv --out " + d + "/replay.csv"), 0);
  const std::string replay = core::ReadFile(dir / "replay.csv");
  EXPECT_NE(replay.find("0,0.6,0.5,0.1,0.1,"), std::string::npos) << replay;  // x 0.5 → 0.6
  EXPECT_NE(replay.find("1,0.7,0.45,0.1,0.1,"), std::string::npos) << replay;  // 0.5 clipped to 0.1
  // Bad input is a one-line error and a non-zero exit.
  EXPECT_NE(RunRsd(rsd + " env replay --env risky-pointmass --actions " + d + "/plans.csv"), 0);
  EXPECT_NE(RunRsd(rsd + " eval --run " + d + "/run --env risky-pointmass --risk cvar:7"), 0);
  EXPECT_NE(RunRsd(rsd + " data info " + d + "/missing.h5"), 0);
}

// The baselines through the same commands: `rsd train --algo`, `--resume`, `rsd eval` (its JSON's
// per-seed mean equals the mean of that seed's returns in the episodes CSV), `rsd act`, and the
// errors for settings a baseline does not have.
TEST(EndToEnd, BaselinesTrainEvalAct) {
  testing::TempDir dir;
  const std::string rsd = RSD_BINARY;
  const std::string d = dir.path().string();
  ASSERT_EQ(RunRsd(rsd + " collect --env risky-pointmass --out " + d + "/pm.h5 --set collect.total_steps=300"
                " --set collect.random_steps=200 --set sac.hidden=32 --set sac.batch=32"), 0);
  const std::string small = " --set train.steps=6 --set train.batch=16 --set train.checkpoint_every=3";
  ASSERT_EQ(RunRsd(rsd + " train --algo cql --data " + d + "/pm.h5 --config " RSD_SOURCE_DIR
                "/configs/baselines/cql_pointmass_cpu.toml --out " + d + "/cql --seeds 0,1 --set cql.hidden=16" + small), 0);
  ASSERT_EQ(RunRsd(rsd + " train --data " + d + "/pm.h5 --out " + d + "/cql --seeds 0,1 --resume --set train.steps=8"), 0);
  EXPECT_NE(core::ReadFile(dir / "cql/seed_1/train_log.csv").find("\n8,"), std::string::npos);
  ASSERT_EQ(RunRsd(rsd + " eval --run " + d + "/cql --env risky-pointmass --episodes 4"), 0);
  const nlohmann::json e = nlohmann::json::parse(core::ReadFile(dir / "cql/eval/mean.json"));
  EXPECT_EQ(e.at("algo").get<std::string>(), "cql");
  EXPECT_EQ(e.at("train_steps").get<int>(), 8);
  ASSERT_EQ(e.at("per_seed").size(), 2U);
  const std::string csv = core::ReadFile(dir / "cql/eval/mean_episodes.csv");
  const std::vector<double> seeds = CsvColumn(csv, "seed"), returns = CsvColumn(csv, "return");
  for (int s = 0; s < 2; ++s) {
    double sum = 0;
    int n = 0;
    for (size_t i = 0; i < seeds.size(); ++i) {
      if (seeds[i] == s) {
        sum += returns[i];
        ++n;
      }
    }
    ASSERT_EQ(n, 4);
    EXPECT_NEAR(e.at("per_seed").at(s).at("mean").get<double>(), sum / n, 1e-4 * (1 + std::abs(sum / n)));
  }
  EXPECT_EQ(e.at("checkpoint_steps"), nlohmann::json({8, 8}));
  EXPECT_NE(core::ReadFile(dir / "cql/report.md").find("| paper cql |"), std::string::npos);
  // An earlier checkpoint (a learning-curve point) is evaluated into its own folder; the final
  // figures stay as they were.
  const std::string final_json = core::ReadFile(dir / "cql/eval/mean.json");
  ASSERT_EQ(RunRsd(rsd + " eval --run " + d + "/cql --env risky-pointmass --episodes 4 --checkpoint 3"), 0);
  const nlohmann::json early = nlohmann::json::parse(core::ReadFile(dir / "cql/eval/step_00000003/mean.json"));
  EXPECT_EQ(early.at("checkpoint_steps"), nlohmann::json({3, 3}));
  EXPECT_EQ(core::ReadFile(dir / "cql/eval/mean.json"), final_json);
  std::string out;
  ASSERT_EQ(RunRsdCapturing(rsd + " act --run " + d + "/cql --obs 0.8,0.8,0.1,0.1", dir / "act.log", out), 0);
  const nlohmann::json act = nlohmann::json::parse(out);
  ASSERT_EQ(act.at("action").size(), 2U);
  EXPECT_LE(std::abs(act.at("action").at(0).get<double>()), 0.1);  // PointMass's bounds
  EXPECT_NE(RunRsd(rsd + " eval --run " + d + "/cql --env risky-pointmass --episodes 2 --risk cvar:0.1"), 0);
  EXPECT_NE(RunRsd(rsd + " eval --run " + d + "/cql --env risky-pointmass --episodes 2 --scale 3"), 0);
  EXPECT_NE(RunRsd(rsd + " eval --run " + d + "/cql --env risky-pointmass --episodes 2 --calibration"), 0);
  EXPECT_NE(RunRsd(rsd + " train --algo td3 --data " + d + "/pm.h5 --out " + d + "/td3"), 0);
  EXPECT_NE(RunRsd(rsd + " train --algo cql --data " + d + "/pm.h5 --out " + d + "/bad --set cql.lr=1"), 0);
  ASSERT_EQ(RunRsd(rsd + " train --algo codac --data " + d + "/pm.h5 --config " RSD_SOURCE_DIR
                "/configs/baselines/codac_pointmass_cpu.toml --out " + d + "/codac --set codac.hidden=16" + small), 0);
  ASSERT_EQ(RunRsd(rsd + " eval --run " + d + "/codac --env risky-pointmass --episodes 2"), 0);
  const nlohmann::json c = nlohmann::json::parse(core::ReadFile(dir / "codac/eval/cvar_0.1.json"));
  EXPECT_NE(c.at("options").dump().find("codac.critic='qr'"), std::string::npos) << c.at("options").dump();
  // An agent that samples as it acts (Diffusion-QL's candidates) evaluated side by side on two
  // threads gives the episodes of one seed after the other, row for row.
  ASSERT_EQ(RunRsd(rsd + " train --algo diffusion-ql --data " + d + "/pm.h5 --config " RSD_SOURCE_DIR
                "/configs/baselines/diffusion_ql_pointmass_cpu.toml --out " + d + "/dql --seeds 0,1 --set dql.hidden=16"
                " --set dql.candidates=4" + small), 0);
  std::filesystem::copy(dir / "dql", dir / "dql_one_by_one", std::filesystem::copy_options::recursive);
  ASSERT_EQ(RunRsd(rsd + " eval --run " + d + "/dql --env risky-pointmass --episodes 3 --jobs 2"), 0);
  ASSERT_EQ(RunRsd(rsd + " eval --run " + d + "/dql_one_by_one --env risky-pointmass --episodes 3 --jobs 1"), 0);
  EXPECT_EQ(core::ReadFile(dir / "dql/eval/mean_episodes.csv"), core::ReadFile(dir / "dql_one_by_one/eval/mean_episodes.csv"));
}

// The MuJoCo path: D4RL-quality collection with a freshly trained behaviour SAC, re-collection
// from the saved policies without training, O-RAAC relabelling and Minari import, replay from a
// qpos/qvel start state, and the shipped models found by an installed copy of the binary.
TEST(EndToEnd, MujocoCollectImportReplay) {
  testing::TempDir dir;
  const std::string rsd = RSD_BINARY;
  const std::string d = dir.path().string();
  const std::string tiny = " --set collect.total_steps=600 --set collect.random_steps=300 --set collect.eval_every=200"
                           " --set collect.eval_episodes=1 --set collect.dataset_size=300 --set sac.hidden=32"
                           " --set sac.batch=32 --set env.max_steps=50";
  ASSERT_EQ(RunRsd(rsd + " collect --env risky-hopper --quality medium --train-behavior --out " + d + "/medium.h5" + tiny), 0);
  for (const char* f : {"medium.h5", "behavior/risky-hopper/medium.pt", "behavior/risky-hopper/medium.json",
                        "behavior/risky-hopper/expert.pt"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  }
  // From the saved policies: expert without training; mixed re-runs SAC up to medium and checks it.
  const std::string shipped = "RSD_DATA_DIR=" + d + " ";
  ASSERT_EQ(RunRsd(shipped + rsd + " collect --env risky-hopper --quality expert --out " + d + "/expert.h5" + tiny), 0);
  ASSERT_EQ(RunRsd(shipped + rsd + " collect --env risky-hopper --quality mixed --out " + d + "/mixed.h5" + tiny), 0);
  std::string output;
  EXPECT_NE(RunRsdCapturing(shipped + rsd + " collect --env risky-hopper --quality mixed --out " + d + "/bad.h5" +
                                tiny + " --set collect.seed=5", dir / "log.txt", output), 0);
  EXPECT_NE(output.find("did not reproduce the shipped medium policy"), std::string::npos) << output;
  EXPECT_NE(RunRsdCapturing("RSD_DATA_DIR=" + d + "/nowhere " + rsd + " collect --env risky-walker2d --quality expert"
                            " --out " + d + "/w.h5", dir / "log.txt", output), 0);
  EXPECT_NE(output.find("--train-behavior"), std::string::npos) << output;
  const data::OfflineDataset expert = data::LoadD4rl(dir / "expert.h5");
  EXPECT_EQ(expert.size(), 300);
  EXPECT_EQ(expert.metadata.at("quality"), "expert");
  EXPECT_TRUE(expert.metadata.count("behavior_return_mean"));
  EXPECT_LE(data::LoadD4rl(dir / "mixed.h5").size(), 600);

  // A preset's [quality.<q>] table applies to data of that quality only, and --set still wins.
  core::WriteFileAtomic(dir / "preset.toml",
                        "[plan]\nscale = 10.0\nsteps = 5\n[quality.expert.plan]\nscale = 2.5\n"
                        "[quality.medium.plan]\nsteps = 7\nscale = 3.5\n[train]\nsteps = 2\nbatch = 8\n"
                        "[model]\nhorizon = 4\nplanner_d_model = 16\ncritic_d_model = 16\n");
  ASSERT_EQ(RunRsd(rsd + " train --data " + d + "/expert.h5 --config " + d + "/preset.toml --out " + d + "/q_expert"), 0);
  const std::string expert_config = core::ReadFile(dir / "q_expert/config.toml");
  EXPECT_NE(expert_config.find("scale = 2.5"), std::string::npos) << expert_config;
  EXPECT_NE(expert_config.find("steps = 5"), std::string::npos) << expert_config;
  EXPECT_EQ(expert_config.find("quality"), std::string::npos) << expert_config;
  ASSERT_EQ(RunRsd(rsd + " train --data " + d + "/medium.h5 --config " + d + "/preset.toml --out " + d +
                   "/q_medium --set plan.scale=4"), 0);
  const std::string medium_config = core::ReadFile(dir / "q_medium/config.toml");
  EXPECT_NE(medium_config.find("scale = 4.0"), std::string::npos) << medium_config;
  EXPECT_NE(medium_config.find("steps = 7"), std::string::npos) << medium_config;

  // Imports: relabel a D4RL-layout file, convert a Minari folder.
  ASSERT_EQ(RunRsd(rsd + " data import d4rl " + d + "/expert.h5 --relabel hopper --out " + d + "/relabelled.h5"), 0);
  EXPECT_TRUE(data::LoadD4rl(dir / "relabelled.h5").metadata.count("relabel"));
  testing::WriteMinari(dir / "minari");
  ASSERT_EQ(RunRsd(rsd + " data import minari " + d + "/minari --out " + d + "/from_minari.h5"), 0);
  EXPECT_EQ(data::LoadD4rl(dir / "from_minari.h5").size(), 5);

  // Replay from a full state (qpos 6 + qvel 6); the first row's height is near the given 1.3.
  core::WriteFileAtomic(dir / "a.csv", "0,0,0\n0.5,0.5,0.5\n");
  ASSERT_EQ(RunRsd(rsd + " env replay --env risky-hopper --init 0,1.3,0,0,0,0,0,0,0,0,0,0 --actions " + d +
                   "/a.csv --out " + d + "/replay.csv"), 0);
  const std::string replay = core::ReadFile(dir / "replay.csv");
  EXPECT_EQ(std::count(replay.begin(), replay.end(), '\n'), 3) << replay;
  EXPECT_NE(replay.find("\n0,1.29"), std::string::npos) << replay;

  // A malformed --model-xml: MuJoCo's message and the file's name, non-zero exit.
  core::WriteFileAtomic(dir / "broken.xml", "<mujoco><worldbody><body>\n</mujoco>\n");
  EXPECT_NE(RunRsdCapturing(rsd + " env replay --env risky-hopper --model-xml " + d + "/broken.xml --actions " + d +
                                "/a.csv", dir / "log.txt", output), 0);
  EXPECT_NE(output.find(d + "/broken.xml"), std::string::npos) << output;
  EXPECT_NE(output.find("XML"), std::string::npos) << output;

  // An installed copy, run from elsewhere, still has its robots (they are embedded).
  std::filesystem::create_directories(dir / "prefix/bin");
  std::filesystem::copy_file(rsd, dir / "prefix/bin/rsd");
  core::WriteFileAtomic(dir / "ant.csv", "30,30,-30,-30,30,30,-30,-30\n");
  EXPECT_EQ(RunRsd("cd / && " + d + "/prefix/bin/rsd env replay --env risky-ant --actions " + d + "/ant.csv"), 0);
}

// `rsd bench` names what it ran on and states each workload's FLOP floor consistently: the floor is
// the workload's FLOPs (gflops × time) at the sgemm rate it measured, and times_floor the measured
// time over it. Only the arithmetic between the printed numbers is checked, never a speed.
TEST(EndToEnd, BenchReportsItsMachineAndFlopFloor) {
  testing::TempDir dir;
  const std::string rsd = RSD_BINARY;
  const std::string small = " --repeats 1 --warmup 0 --d-model 32 --depth 1 --heads 2 --horizon 4 --batch 8";
  for (const char* what : {"plan", "train", "critic"}) {
    std::string output;
    ASSERT_EQ(RunRsdCapturing(rsd + " bench --what " + what + small, dir / "bench.txt", output), 0) << output;
    const nlohmann::json j = nlohmann::json::parse(output);
    EXPECT_FALSE(j.at("cpu").get<std::string>().empty()) << what;
    EXPECT_TRUE(j.at("cpu_features").is_array()) << what;
    const std::string key = std::string(what) + (std::string(what) == "plan" ? "_ms" : "_step_ms");
    const double ms = j.at(key).get<double>(), floor_ms = j.at("flop_floor_ms").get<double>();
    const double flops = j.at("gflops").get<double>() * ms * 1e6;
    EXPECT_GT(floor_ms, 0) << what;
    EXPECT_NEAR(floor_ms, flops / (j.at("sgemm_gflops").get<double>() * 1e6), 1e-9 * flops) << what;
    EXPECT_NEAR(j.at("times_floor").get<double>(), ms / floor_ms, 1e-9 * ms / floor_ms) << what;
  }
}

}  // namespace
}  // namespace rsd
