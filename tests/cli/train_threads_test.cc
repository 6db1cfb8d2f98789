// `rsd train`'s thread count (train.threads, issue #21) through the real binary, for RS-Diffuser and
// every baseline at its PointMass preset's sizes (so that the products, the LayerNorms and the
// attention split into bands on two threads; a tiny model would run every pass on one thread).
//
// Properties:
//   - the weights after a few steps are the same bytes on one thread and on two: every pass that
//     splits its work across threads gives each output element the sums of one thread. This is what
//     lets train.threads default to 0 (every core this process may use) without changing a result:
//     one seed trained alone takes both cores of a 2-core machine, two seeds side by side one each;
//   - train.threads = 0 resolves to the process's share of the cores: a single seed to every core,
//     each of two seeds trained side by side (--seeds 0,1) to half of them, as the log line says.
#include <cstdlib>
#include <filesystem>
#include <string>

#include "cli/rsd_process.h"
#include "rsd/agents/checkpoint_layout.h"
#include "rsd/agents/run_dir.h"
#include "rsd/core/atomic_file.h"
#include "test_util.h"

namespace rsd {
namespace {

namespace fs = std::filesystem;
using testing::RunToEnd;

struct Case {
  const char* name;     // the test's and its folder's name
  const char* algo;
  const char* config;   // under configs/
  const char* weights;  // the checkpoint's weight file
  const char* extra;    // settings that switch on the paths the preset leaves off
};

class TrainThreads : public testing::TinyPointMassSuite<::testing::TestWithParam<Case>> {
 protected:
  static std::string TrainArguments(const fs::path& out, const std::string& extra) {
    const Case& c = GetParam();
    return std::string("train --algo ") + c.algo + " --data " + (data_dir() / "pm.h5").string() +
           " --config " RSD_SOURCE_DIR "/configs/" + c.config + " --out " + out.string() +
           " --set train.steps=4 --set train.checkpoint_every=4 --set train.log_every=2 " + c.extra + " " + extra;
  }
};

TEST_P(TrainThreads, SameWeightsOnOneAndTwoThreads) {
  const fs::path d = data_dir() / GetParam().name;
  for (const int threads : {1, 2}) {
    const fs::path log = d.string() + "_t" + std::to_string(threads) + ".log";
    ASSERT_EQ(RunToEnd(TrainArguments(d / ("t" + std::to_string(threads)),
                                      "--set train.threads=" + std::to_string(threads)), log), 0)
        << core::ReadFile(log);
    EXPECT_NE(core::ReadFile(log).find("on " + std::to_string(threads) + " thread(s)"), std::string::npos)
        << core::ReadFile(log);
  }
  const std::string one = core::ReadFile(agents::LatestCheckpoint(agents::SeedDir(d / "t1", 0)) / GetParam().weights);
  const std::string two = core::ReadFile(agents::LatestCheckpoint(agents::SeedDir(d / "t2", 0)) / GetParam().weights);
  ASSERT_FALSE(one.empty());
  EXPECT_TRUE(one == two) << GetParam().algo << ": the weights after 4 steps differ between 1 and 2 threads";
}

INSTANTIATE_TEST_SUITE_P(
    EveryAlgorithm, TrainThreads,
    ::testing::Values(
        Case{"rs_diffuser", "rs-diffuser", "pointmass_cpu.toml", "model.pt", "--set model.ranking_critic=clean"},
        // The planner's and the critic's halves of a step run side by side on two threads; here the
        // critic's half also draws noise (the diffusion decoder) and learns on its own batch.
        Case{"rs_diffuser_own_critic_batch", "rs-diffuser", "pointmass_cpu.toml", "model.pt",
             "--set model.invdyn_kind=diffusion --set train.critic_risky_fraction=0.3"},
        // The default splits each step's rows into two groups (train.row_groups = 2); one group is
        // the whole batch in one pass, with the planner's and the critic's halves side by side.
        Case{"rs_diffuser_one_row_group", "rs-diffuser", "pointmass_cpu.toml", "model.pt", "--set train.row_groups=1"},
        Case{"cql", "cql", "baselines/cql_pointmass_cpu.toml", "agent.pt", "--set cql.auto_alpha=true"},
        Case{"codac", "codac", "baselines/codac_pointmass_cpu.toml", "agent.pt", "--set codac.critic=iqn"},
        Case{"oraac", "oraac", "baselines/oraac_pointmass_cpu.toml", "agent.pt", ""},
        Case{"owcpg", "owcpg", "baselines/owcpg_pointmass_cpu.toml", "agent.pt", ""},
        Case{"diffusion_ql", "diffusion-ql", "baselines/diffusion_ql_pointmass_cpu.toml", "agent.pt", ""},
        Case{"udac", "udac", "baselines/udac_pointmass_cpu.toml", "agent.pt", ""}),
    [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.name); });

class TrainThreadsDefault : public testing::TinyPointMassSuite<> {};

// A run whose saved config predates train.row_groups (its line removed here, as runs before
// session 26 were written) resumes with one group, so that its resumed steps are the bytes of an
// uninterrupted one-group run; the default of 2 would give other bytes (checked too).
TEST_F(TrainThreadsDefault, ARunSavedBeforeRowGroupsResumesWithOneGroup) {
  const std::string base = "train --data " + (data_dir() / "pm.h5").string() +
                           " --config " RSD_SOURCE_DIR "/configs/pointmass_cpu.toml --set train.checkpoint_every=2"
                           " --set train.threads=1 --set train.log_every=2";
  const auto run = [&](const std::string& name, const std::string& extra) {
    const fs::path log = data_dir() / (name + ".log");
    EXPECT_EQ(RunToEnd(base + " --out " + (data_dir() / name).string() + " " + extra, log), 0) << core::ReadFile(log);
    return core::ReadFile(log);
  };
  run("straight", "--set train.steps=4 --set train.row_groups=1");
  run("two_groups", "--set train.steps=4");
  run("old", "--set train.steps=2 --set train.row_groups=1");
  const fs::path saved = data_dir() / "old" / "config.toml";
  std::string config = core::ReadFile(saved);
  const size_t line = config.find("row_groups = 1\n");
  ASSERT_NE(line, std::string::npos) << config;
  config.erase(line, std::string("row_groups = 1\n").size());
  core::WriteFileAtomic(saved, config);
  const std::string resumed = run("old", "--resume --set train.steps=4");
  EXPECT_NE(resumed.find("predates train.row_groups"), std::string::npos) << resumed;
  const auto weights = [&](const std::string& name) {
    return core::ReadFile(agents::LatestCheckpoint(agents::SeedDir(data_dir() / name, 0)) / "model.pt");
  };
  EXPECT_TRUE(weights("old") == weights("straight")) << "the resumed one-group run left the one-group weights";
  EXPECT_FALSE(weights("two_groups") == weights("straight")) << "two groups should round differently";
}

// train.threads = 0 (the presets' value): every core this process may use — OMP_NUM_THREADS here,
// set to 2 for the children (ctest runs each test with 1) — for one seed, half of them for each of
// two seeds side by side. Thread counts above the machine's cores only oversubscribe it.
TEST_F(TrainThreadsDefault, ZeroIsTheProcessShareOfTheCores) {
  const char* before = std::getenv("OMP_NUM_THREADS");
  const std::string saved = before != nullptr ? before : "";
  setenv("OMP_NUM_THREADS", "2", 1);
  const std::string base = "train --algo owcpg --data " + (data_dir() / "pm.h5").string() +
                           " --config " RSD_SOURCE_DIR "/configs/baselines/owcpg_pointmass_cpu.toml"
                           " --set train.steps=2 --set train.checkpoint_every=2 --set train.threads=0";
  const fs::path single_log = data_dir() / "single.log";
  const int single = RunToEnd(base + " --out " + (data_dir() / "single").string(), single_log);
  const fs::path pair_log = data_dir() / "pair.log";
  const int pair = RunToEnd(base + " --seeds 0,1 --jobs 2 --out " + (data_dir() / "pair").string(), pair_log);
  if (before != nullptr) {
    setenv("OMP_NUM_THREADS", saved.c_str(), 1);
  } else {
    unsetenv("OMP_NUM_THREADS");
  }
  ASSERT_EQ(single, 0) << core::ReadFile(single_log);
  EXPECT_NE(core::ReadFile(single_log).find("on 2 thread(s)"), std::string::npos) << core::ReadFile(single_log);
  ASSERT_EQ(pair, 0) << core::ReadFile(pair_log);
  for (const int seed : {0, 1}) {
    const std::string worker = core::ReadFile(data_dir() / "pair" / "logs" / fmt::format("train_seed_{}.log", seed));
    EXPECT_NE(worker.find("on 1 thread(s)"), std::string::npos) << worker;
  }
}

}  // namespace
}  // namespace rsd
