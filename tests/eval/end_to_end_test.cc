// End-to-end smoke test of the `rsd` program: collect tiny data, train a few steps for two seeds,
// plan, evaluate a risk list, and check every artifact the quickstart promises.
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "rsd/core/atomic_file.h"
#include "test_util.h"

namespace rsd {
namespace {

int RunRsd(const std::string& command) { return std::system((command + " > /dev/null 2>&1").c_str()); }

TEST(EndToEnd, CollectTrainPlanEvalReport) {
  testing::TempDir dir;
  const std::string rsd = RSD_BINARY;
  const std::string d = dir.path().string();
  ASSERT_EQ(RunRsd(rsd + " collect --env risky-pointmass --out " + d + "/pm.h5 --set collect.total_steps=400"
                " --set collect.random_steps=200 --set sac.hidden=32 --set sac.batch=32"), 0);
  ASSERT_EQ(RunRsd(rsd + " data info " + d + "/pm.h5"), 0);
  ASSERT_EQ(RunRsd(rsd + " train --data " + d + "/pm.h5 --config " RSD_SOURCE_DIR "/configs/pointmass_cpu.toml"
                " --out " + d + "/run --seeds 0,1 --set train.steps=3 --set train.batch=8 --set model.horizon=4"
                " --set model.planner_d_model=16 --set model.critic_d_model=16 --set train.checkpoint_every=2"), 0);
  // Training into an existing run without --resume refuses and keeps the model.
  EXPECT_NE(RunRsd(rsd + " train --data " + d + "/pm.h5 --out " + d + "/run --seeds 0"), 0);
  ASSERT_EQ(RunRsd(rsd + " plan --run " + d + "/run --state 0.8,0.8,0.1,0.1 -n 4 --out " + d + "/plans.csv"), 0);
  ASSERT_EQ(RunRsd(rsd + " eval --run " + d + "/run --env risky-pointmass --risk cvar:0.1,upper:0.1 --episodes 3"
                " --steps 2"), 0);
  for (const char* f : {"run/config.toml", "run/dataset.json", "run/report.md", "run/commands.txt",
                        "run/seed_0/train_log.csv", "run/seed_1/checkpoints/latest", "run/eval/cvar_0.1.json",
                        "run/eval/none.json", "run/eval/upper_0.1_episodes.csv", "plans.csv"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  }
  const nlohmann::json e = nlohmann::json::parse(core::ReadFile(dir / "run/eval/cvar_0.1.json"));
  EXPECT_EQ(e.at("per_seed").size(), 2U);
  EXPECT_EQ(e.at("aggregate").at("seeds").get<int>(), 2);
  EXPECT_TRUE(e.at("aggregate").at("cvar_0.1").at("mean").is_number());
  const std::string report = core::ReadFile(dir / "run/report.md");
  EXPECT_NE(report.find("| `cvar:0.1` |"), std::string::npos);
  EXPECT_NE(report.find("## Commands"), std::string::npos);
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

}  // namespace
}  // namespace rsd
