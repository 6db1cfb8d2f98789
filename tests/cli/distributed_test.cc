// Data-parallel training through the real `rsd` binary (issue #23): ranks are child processes on
// loopback, started by `rsd train --nproc 2` or one by one with --world-size/--rank.
//
// Properties:
//   - two processes with global batch B follow the one-process run with batch B: the same windows
//     and noise, split between the ranks, so every logged loss and the final weights agree up to
//     float rounding (the tolerance is derived in the test), while a run that differs only in its
//     seed is far outside it (the comparison can fail);
//   - a resumed two-process run continues bit for bit (same weights file, same log);
//   - a rank that is killed, or that stalls, ends the other rank with an error naming the cause
//     within the timeout, never a hang, and the last checkpoint stays readable;
//   - ranks started with different settings refuse to train, saying what differs, and a job that
//     cannot start ends at once, not after the timeout;
//   - `--seeds` trains seeds side by side in separate processes (`--jobs`), each to the bytes a
//     sequential run gives, for RS-Diffuser and a baseline.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <thread>
#include <tuple>

#include "cli/rsd_process.h"
#include "cli/run_comparison.h"
#include "rsd/agents/checkpoint_layout.h"
#include "rsd/agents/rs_diffuser/model_file.h"
#include "rsd/agents/rs_diffuser/rs_diffuser.h"
#include "rsd/distributed/local_launcher.h"
#include "test_util.h"

namespace rsd {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using testing::RmsDifference;
using testing::RunToEnd;
using testing::SpawnRsd;
using testing::WaitForRsd;

class Distributed : public testing::TinyPointMassSuite<::testing::Test> {
 protected:

  // A small model that still takes every random path a split batch must reproduce: the diffusion
  // inverse dynamics (masked by has_next), redrawn penalties, the emphasised critic batch with its
  // risky-frame head, and the ranking critic.
  static std::string TrainArguments(const fs::path& out, int steps, const std::string& extra = "") {
    return "train --data " + (data_dir() / "pm.h5").string() + " --config " RSD_SOURCE_DIR
           "/configs/pointmass_cpu.toml --out " + out.string() + " --resume --set train.steps=" +
           std::to_string(steps) +
           " --set train.batch=16 --set model.horizon=8 --set model.planner_d_model=32 --set model.critic_d_model=32"
           " --set model.invdyn_kind=diffusion --set model.invdyn_hidden=32 --set model.ranking_critic=clean"
           " --set train.resample_penalties=true --set train.critic_risky_fraction=0.3"
           " --set model.critic_risky_head=0.5 --set train.checkpoint_every=10 --set train.log_every=5 " + extra;
  }
};

// Every parameter of the planner, critic, inverse dynamics and ranking critic, flattened in order.
std::vector<float> Weights(const fs::path& seed_dir) {
  agents::RsDiffuser model = agents::ReadModelFile(agents::LatestCheckpoint(seed_dir));
  std::vector<std::shared_ptr<torch::nn::Module>> modules = {model.planner().ptr(), model.critic().ptr(),
                                                             model.invdyn().module()};
  if (model.ranking_critic()) modules.push_back(model.ranking_critic().ptr());
  std::vector<float> out;
  for (const auto& m : modules) {
    for (const at::Tensor& p : m->parameters()) {
      const at::Tensor c = p.detach().contiguous().to(torch::kFloat32);
      out.insert(out.end(), c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
    }
  }
  return out;
}

TEST_F(Distributed, TwoProcessesFollowTheOneProcessRun) {
  const fs::path d = data_dir();
  constexpr int kSteps = 100;
  ASSERT_EQ(RunToEnd(TrainArguments(d / "one", kSteps), d / "one.log"), 0) << core::ReadFile(d / "one.log");
  ASSERT_EQ(RunToEnd(TrainArguments(d / "two", kSteps, "--nproc 2"), d / "two.log"), 0) << core::ReadFile(d / "two.log");
  ASSERT_EQ(RunToEnd(TrainArguments(d / "other_seed", kSteps, "--set train.seed=1"), d / "other.log"), 0);

  // Tolerance. Splitting the batch changes only the order of float32 additions (each rank sums its
  // rows, the all-reduce adds the ranks' sums): relative rounding of ~1e-7 in every gradient. Most
  // weights then differ by ~1e-8 after 100 steps, but not all: the attention's key biases have a
  // gradient that is zero in exact arithmetic (softmax ignores a shift shared by all keys), so what
  // Adam normalises for them is rounding noise, and they walk by up to lr per step in either run.
  // A maximum over weights would have to allow that walk (2·lr·steps); the root mean square over
  // all weights is dominated by the weights that learn. Measured (Xeon, SkylakeX kernels): RMS
  // 1.5e-6 between one and two processes, 0.25 between two seeds. The bar, 1e-3 of the seed-to-seed
  // RMS, leaves a factor of ~150 for other CPUs and kernels and still fails any split that feeds a
  // rank the wrong windows or noise (that differs like another seed).
  const std::vector<float> reference = Weights(d / "one/seed_0");
  const double split = RmsDifference(reference, Weights(d / "two/seed_0"));
  const double seeds = RmsDifference(reference, Weights(d / "other_seed/seed_1"));
  std::cout << "[ weights  ] RMS of θ(one process) − θ(two processes): " << split << "; − θ(another seed): " << seeds
            << "\n";
  EXPECT_GT(seeds, 0.01) << "another seed trains to nearly the same weights: the comparison could not fail";
  EXPECT_LT(split, 1e-3 * seeds) << "two processes did not take the one-process steps";

  testing::ExpectSameLosses(d / "one/seed_0/train_log.csv", d / "two/seed_0/train_log.csv", kSteps / 5, 1e-3);
  // Rank 0 alone wrote the run; the other rank left nothing behind.
  EXPECT_EQ(agents::CheckpointSteps(d / "two/seed_0"), agents::CheckpointSteps(d / "one/seed_0"));
  EXPECT_NE(core::ReadFile(d / "two.log").find("2 processes"), std::string::npos) << core::ReadFile(d / "two.log");
}

TEST_F(Distributed, ResumedTwoProcessRunContinuesBitForBit) {
  const fs::path d = data_dir();
  ASSERT_EQ(RunToEnd(TrainArguments(d / "straight", 40, "--nproc 2"), d / "straight.log"), 0)
      << core::ReadFile(d / "straight.log");
  ASSERT_EQ(RunToEnd(TrainArguments(d / "resumed", 25, "--nproc 2"), d / "resumed.log"), 0);  // stops between checkpoints
  ASSERT_EQ(RunToEnd(TrainArguments(d / "resumed", 40, "--nproc 2"), d / "resumed.log"), 0)
      << core::ReadFile(d / "resumed.log");
  EXPECT_TRUE(core::ReadFile(agents::LatestCheckpoint(d / "straight/seed_0") / "model.pt") ==
              core::ReadFile(agents::LatestCheckpoint(d / "resumed/seed_0") / "model.pt"))
      << "the resumed two-process run's weights differ from the uninterrupted one's";
  EXPECT_EQ(testing::LogWithoutTimings(d / "straight/seed_0/train_log.csv"),
            testing::LogWithoutTimings(d / "resumed/seed_0/train_log.csv"));
}

// Starts rank 0 and rank 1 of a two-rank job by hand; returns their pids.
std::pair<pid_t, pid_t> StartRanks(const std::string& arguments0, const std::string& arguments1, const fs::path& log0,
                                   const fs::path& log1, double timeout_s) {
  const std::string job = " --world-size 2 --master-port " + std::to_string(distributed::FreeLocalPort()) +
                          " --dist-timeout " + std::to_string(timeout_s);
  const pid_t rank0 = SpawnRsd(arguments0 + job + " --rank 0", log0);
  const pid_t rank1 = SpawnRsd(arguments1 + job + " --rank 1", log1);
  return {rank0, rank1};
}

// Waits until the run has a checkpoint (the ranks are training), at most 60 s.
bool WaitForCheckpoint(const fs::path& seed_dir) {
  const Clock::time_point give_up = Clock::now() + std::chrono::seconds(60);
  while (Clock::now() < give_up && !agents::HasCheckpoint(seed_dir)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return agents::HasCheckpoint(seed_dir);
}

TEST_F(Distributed, AKilledRankEndsTheOtherWithAnError) {
  const fs::path d = data_dir();
  const std::string train = TrainArguments(d / "killed", 100000);
  const auto [rank0, rank1] = StartRanks(train, train, d / "k0.log", d / "k1.log", 30);
  ASSERT_TRUE(WaitForCheckpoint(d / "killed/seed_0")) << core::ReadFile(d / "k0.log");
  const Clock::time_point killed_at = Clock::now();
  kill(rank1, SIGKILL);
  EXPECT_EQ(WaitForRsd(rank1), 128 + SIGKILL);
  EXPECT_EQ(WaitForRsd(rank0), 1) << core::ReadFile(d / "k0.log");
  const double seconds = std::chrono::duration<double>(Clock::now() - killed_at).count();
  EXPECT_LT(seconds, 30.0) << "rank 0 took longer than --dist-timeout to notice";
  const std::string log = core::ReadFile(d / "k0.log");
  EXPECT_NE(log.find("rank 0 of 2"), std::string::npos) << log;
  EXPECT_NE(log.find("--resume"), std::string::npos) << log;
  // The last checkpoint is whole: it loads, and the run resumes from it (here in one process: the
  // checkpoint does not depend on how many processes wrote it).
  EXPECT_NO_THROW(agents::ReadModelFile(agents::LatestCheckpoint(d / "killed/seed_0")));
  const int64_t resumed_from = agents::CheckpointSteps(d / "killed/seed_0").back();
  EXPECT_EQ(RunToEnd(TrainArguments(d / "killed", resumed_from + 3), d / "k_resume.log"), 0)
      << core::ReadFile(d / "k_resume.log");
}

TEST_F(Distributed, AStalledRankEndsTheOtherWithinTheTimeout) {
  const fs::path d = data_dir();
  const std::string train = TrainArguments(d / "stalled", 100000);
  constexpr double kTimeout = 3.0;
  const auto [rank0, rank1] = StartRanks(train, train, d / "s0.log", d / "s1.log", kTimeout);
  ASSERT_TRUE(WaitForCheckpoint(d / "stalled/seed_0")) << core::ReadFile(d / "s0.log");
  const Clock::time_point stalled_at = Clock::now();
  kill(rank1, SIGSTOP);
  EXPECT_EQ(WaitForRsd(rank0), 1) << core::ReadFile(d / "s0.log");
  const double seconds = std::chrono::duration<double>(Clock::now() - stalled_at).count();
  kill(rank1, SIGKILL);
  WaitForRsd(rank1);
  std::cout << "[ stall    ] rank 0 stopped " << seconds << " s after rank 1 stalled (timeout " << kTimeout << " s)\n";
  EXPECT_LT(seconds, kTimeout + 20.0) << "rank 0 hung";
  const std::string log = core::ReadFile(d / "s0.log");
  EXPECT_NE(log.find("--dist-timeout"), std::string::npos) << log;
}

TEST_F(Distributed, RanksWithDifferentSettingsRefuseToTrain) {
  const fs::path d = data_dir();
  const auto [rank0, rank1] = StartRanks(TrainArguments(d / "differ", 20), TrainArguments(d / "differ", 20, "--set train.seed=1"),
                                         d / "d0.log", d / "d1.log", 30);
  EXPECT_EQ(WaitForRsd(rank0), 1);
  EXPECT_EQ(WaitForRsd(rank1), 1);
  const std::string log = core::ReadFile(d / "d0.log");
  EXPECT_NE(log.find("disagree on the training seed"), std::string::npos) << log;
  EXPECT_FALSE(agents::HasCheckpoint(d / "differ/seed_0"));

  // A batch that does not split evenly is refused before anything is trained.
  EXPECT_EQ(RunToEnd(TrainArguments(d / "uneven", 20, "--nproc 3"), d / "uneven.log"), 1);
  EXPECT_NE(core::ReadFile(d / "uneven.log").find("must split evenly"), std::string::npos)
      << core::ReadFile(d / "uneven.log");
  // A second job into a trained run without --resume: every rank refuses before the rendezvous, so
  // the launcher ends at once instead of a rank waiting out --dist-timeout for the one that stopped.
  ASSERT_EQ(RunToEnd(TrainArguments(d / "trained", 2, "--nproc 2"), d / "trained.log"), 0);
  std::string again = TrainArguments(d / "trained", 2, "--nproc 2 --dist-timeout 120");
  again.erase(again.find(" --resume"), std::string(" --resume").size());
  const Clock::time_point start = Clock::now();
  EXPECT_EQ(RunToEnd(again, d / "again.log"), 1);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 60.0) << core::ReadFile(d / "again.log");
  EXPECT_NE(core::ReadFile(d / "again.log").find("already holds a trained model"), std::string::npos)
      << core::ReadFile(d / "again.log");
}

TEST_F(Distributed, SeedsSideBySideGiveTheSequentialSeedsBitForBit) {
  const fs::path d = data_dir();
  const std::string cql = "train --algo cql --data " + (d / "pm.h5").string() +
                          " --config " RSD_SOURCE_DIR "/configs/baselines/cql_pointmass_cpu.toml"
                          " --set train.steps=12 --set train.batch=16 --set train.checkpoint_every=6 --seeds 0,1,2";
  for (const auto& [name, train, weights] :
       {std::tuple<std::string, std::string, std::string>{"rsd", TrainArguments(d / "rsd", 12, "--seeds 0,1,2"), "model.pt"},
        {"cql", cql + " --out " + (d / "cql").string(), "agent.pt"}}) {
    // The same command twice: one seed after the other, then two at a time.
    ASSERT_EQ(RunToEnd(train + " --jobs 1", d / "seq.log"), 0) << core::ReadFile(d / "seq.log");
    fs::rename(d / name, d / (name + "_sequential"));
    ASSERT_EQ(RunToEnd(train + " --jobs 2", d / "par.log"), 0) << core::ReadFile(d / "par.log");
    const std::string log = core::ReadFile(d / "par.log");
    EXPECT_NE(log.find("2 at a time in separate processes"), std::string::npos) << log;
    for (int seed = 0; seed < 3; ++seed) {
      const std::string dir = "seed_" + std::to_string(seed);
      EXPECT_TRUE(core::ReadFile(agents::LatestCheckpoint(d / (name + "_sequential") / dir) / weights) ==
                  core::ReadFile(agents::LatestCheckpoint(d / name / dir) / weights))
          << name << " " << dir << ": the side-by-side run's weights differ from the sequential run's";
      EXPECT_NE(log.find("seed " + std::to_string(seed) + ": steps 0→12"), std::string::npos) << log;
      EXPECT_TRUE(fs::exists(d / name / "logs" / ("train_seed_" + std::to_string(seed) + ".log")));
    }
  }
}

}  // namespace
}  // namespace rsd
