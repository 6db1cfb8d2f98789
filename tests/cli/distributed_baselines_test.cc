// Data-parallel training of every baseline through the real `rsd` binary (issue #23): two ranks on
// loopback (`rsd train --algo A --nproc 2`) against one process.
//
// Properties, for CQL, CODAC, O-RAAC, OWCPG, Diffusion-QL and UDAC, each with the options that take
// every random and every whole-batch path (temperature and Lagrange steps, the IQN fractions, EMA,
// delayed actor steps):
//   - two processes with global batch B follow the one-process run with batch B: every rank draws
//     the noise of all B rows and keeps its own, and every optimizer step averages the gradients
//     first, so the logged losses and the final weights agree up to float rounding, while a run that
//     differs only in its seed is far outside the tolerance (the comparison can fail). An agent that
//     skips the averaging before one of its optimizer steps, or draws noise for its own rows only,
//     fails here;
//   - a two-process run stopped between checkpoints and resumed ends with the bytes of the
//     uninterrupted two-process run.
#include <filesystem>

#include "cli/rsd_process.h"
#include "cli/run_comparison.h"
#include "rsd/agents/checkpoint_layout.h"
#include "rsd/agents/offline/offline_trainer.h"
#include "rsd/agents/run_dir.h"
#include "rsd/core/config.h"
#include "test_util.h"

namespace rsd {
namespace {

namespace fs = std::filesystem;
using testing::RmsDifference;
using testing::RunToEnd;

struct Case {
  const char* algo;
  const char* preset;  // configs/baselines/<preset>_pointmass_cpu.toml
  const char* extra;   // settings that switch on the paths the preset leaves off
};

class DistributedBaselines : public testing::TinyPointMassSuite<::testing::TestWithParam<Case>> {
 protected:

  static std::string TrainArguments(const fs::path& out, int steps, const std::string& extra = "") {
    const Case& c = GetParam();
    return std::string("train --algo ") + c.algo + " --data " + (data_dir() / "pm.h5").string() +
           " --config " RSD_SOURCE_DIR "/configs/baselines/" + c.preset + "_pointmass_cpu.toml --out " + out.string() +
           " --resume --set train.steps=" + std::to_string(steps) +
           " --set train.batch=16 --set train.checkpoint_every=20 --set train.log_every=5 " + c.extra + " " + extra;
  }
};

// Every parameter of every module the agent's checkpoint holds (targets and EMA copies included).
std::vector<float> AgentWeights(const fs::path& run, int seed) {
  core::Config config = core::Config::FromFile(run / "config.toml");
  auto agent = agents::offline::LoadOfflineAgent(agents::LatestCheckpoint(agents::SeedDir(run, seed)), config);
  std::vector<float> out;
  for (const auto& [name, module] : agent->Modules()) {
    for (const at::Tensor& p : module->parameters()) {
      const at::Tensor c = p.detach().contiguous().to(torch::kFloat32);
      out.insert(out.end(), c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
    }
  }
  return out;
}

TEST_P(DistributedBaselines, TwoProcessesFollowTheOneProcessRunAndResumeBitForBit) {
  const fs::path d = data_dir() / GetParam().preset;
  constexpr int kSteps = 40;
  ASSERT_EQ(RunToEnd(TrainArguments(d / "one", kSteps), d.string() + "_one.log"), 0)
      << core::ReadFile(d.string() + "_one.log");
  ASSERT_EQ(RunToEnd(TrainArguments(d / "two", kSteps, "--nproc 2"), d.string() + "_two.log"), 0)
      << core::ReadFile(d.string() + "_two.log");
  ASSERT_EQ(RunToEnd(TrainArguments(d / "other_seed", kSteps, "--set train.seed=1"), d.string() + "_other.log"), 0);
  EXPECT_NE(core::ReadFile(d.string() + "_two.log").find("2 processes"), std::string::npos)
      << core::ReadFile(d.string() + "_two.log");

  // Tolerance: splitting the batch only reorders float32 additions (each rank sums its rows, the
  // all-reduce adds the ranks' sums), relative rounding of ~1e-7 per gradient, which Adam's
  // normalisation can lift to ~lr per step for weights whose gradient is rounding noise. Measured
  // (Xeon, SkylakeX kernels) after 40 steps: RMS 5e-10 to 8e-7 between one and two processes over
  // the six agents, 0.05 to 0.09 between two seeds. The bar, 1e-3 of the seed-to-seed RMS, leaves a
  // factor of > 60 for other CPUs and kernels and still fails a rank fed the wrong noise (that
  // differs like another seed). An optimizer step left unaveraged fails sooner: the ranks' weights
  // part, and the digest comparison at the first checkpoint ends the job (tried on UDAC's actor).
  const std::vector<float> reference = AgentWeights(d / "one", 0);
  const double split = RmsDifference(reference, AgentWeights(d / "two", 0));
  const double seeds = RmsDifference(reference, AgentWeights(d / "other_seed", 1));
  std::cout << "[ weights  ] " << GetParam().algo << ": RMS of θ(one process) − θ(two processes): " << split
            << "; − θ(another seed): " << seeds << "\n";
  EXPECT_GT(seeds, 0.01) << "another seed trains to nearly the same weights: the comparison could not fail";
  EXPECT_LT(split, 1e-3 * seeds) << "two processes did not take the one-process steps";
  testing::ExpectSameLosses(d / "one/seed_0/train_log.csv", d / "two/seed_0/train_log.csv", kSteps / 5, 1e-3);
  EXPECT_EQ(agents::CheckpointSteps(d / "two/seed_0"), agents::CheckpointSteps(d / "one/seed_0"));

  // Stopped between checkpoints (25 of 40 steps: the last checkpoint is step 20), then resumed.
  ASSERT_EQ(RunToEnd(TrainArguments(d / "resumed", 25, "--nproc 2"), d.string() + "_r1.log"), 0);
  ASSERT_EQ(RunToEnd(TrainArguments(d / "resumed", kSteps, "--nproc 2"), d.string() + "_r2.log"), 0)
      << core::ReadFile(d.string() + "_r2.log");
  EXPECT_TRUE(core::ReadFile(agents::LatestCheckpoint(d / "two/seed_0") / "agent.pt") ==
              core::ReadFile(agents::LatestCheckpoint(d / "resumed/seed_0") / "agent.pt"))
      << "the resumed two-process run's weights differ from the uninterrupted one's";
  EXPECT_EQ(testing::LogWithoutTimings(d / "two/seed_0/train_log.csv"),
            testing::LogWithoutTimings(d / "resumed/seed_0/train_log.csv"));
}

INSTANTIATE_TEST_SUITE_P(
    EveryBaseline, DistributedBaselines,
    ::testing::Values(Case{"cql", "cql", "--set cql.auto_alpha=true --set cql.bc_steps=10"},
                      Case{"codac", "codac", "--set codac.critic=iqn --set codac.auto_alpha=true"},
                      Case{"oraac", "oraac", ""}, Case{"owcpg", "owcpg", ""},
                      Case{"diffusion-ql", "diffusion_ql", "--set dql.ema_start=10"}, Case{"udac", "udac", ""}),
    [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.preset); });

}  // namespace
}  // namespace rsd
