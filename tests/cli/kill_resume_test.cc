// Kill and resume through the real `rsd` binary (issue #17 part 4): `rsd train`, `rsd collect` and
// `rsd eval` run as child processes and are killed with SIGKILL at chosen points, some at random
// times and some the moment a temporary checkpoint or output appears (a kill during the write).
//
// Properties:
//   - train: restarting with --resume until it finishes gives the uninterrupted run's final weights
//     byte for byte, the same train_log.csv (every row and column but the wall-clock one), the same
//     sampler and generator state, and two more steps from each give identical weights again (so the
//     optimizer state is the same); no temporary is left anywhere in the run;
//   - collect: a killed collection leaves no dataset (and no temporary once collection runs again);
//     the dataset an earlier collection wrote to the same path survives a killed one unchanged;
//   - eval: a killed evaluation leaves the results of an earlier one intact and readable.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "rsd/core/rng.h"
#include "cli/rsd_process.h"
#include "test_util.h"

namespace rsd {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

using testing::SpawnRsd;
using testing::WaitForRsd;
using testing::RunToEnd;

// Names under `dir` that a writer left behind (WriteAtomic's ".NAME.tmp-PID-N").
std::vector<std::string> Temporaries(const fs::path& dir) {
  // The child renames and removes files while this runs: iterate without throwing.
  std::vector<std::string> found;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().filename().string().find(".tmp-") != std::string::npos) found.push_back(it->path().string());
  }
  return found;
}

enum class KillAt { kRandomTime, kDuringWrite };

struct KillOutcome {
  bool killed = false;       // the child was still running when the signal went
  bool mid_write = false;    // it left a temporary behind: the kill landed inside a write
};

// Starts `rsd ARGS`, waits `delay`, then kills it at once (kRandomTime) or as soon as a temporary
// appears under `watched` (kDuringWrite, giving up after 5 s), and reports what happened.
KillOutcome StartAndKill(const std::string& arguments, const fs::path& log, KillAt when, std::chrono::microseconds delay,
                         const fs::path& watched) {
  const pid_t pid = SpawnRsd(arguments, log);
  std::this_thread::sleep_for(delay);
  if (when == KillAt::kDuringWrite) {
    const Clock::time_point give_up = Clock::now() + std::chrono::seconds(5);
    while (Clock::now() < give_up && Temporaries(watched).empty()) std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  KillOutcome outcome;
  outcome.killed = kill(pid, SIGKILL) == 0;
  outcome.killed = outcome.killed && WaitForRsd(pid) == 128 + SIGKILL;
  outcome.mid_write = outcome.killed && !Temporaries(watched).empty();
  return outcome;
}

class KillAndResume : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    ASSERT_EQ(testing::CollectTinyPointMass(dir_->path() / "pm.h5", dir_->path() / "collect.log"), 0);
  }
  static void TearDownTestSuite() { delete dir_; }

  static std::string TrainArguments(const fs::path& out, int steps) {
    return "train --data " + (dir_->path() / "pm.h5").string() + " --config " RSD_SOURCE_DIR
           "/configs/pointmass_cpu.toml --out " + out.string() + " --seeds 0 --resume" +
           " --set train.steps=" + std::to_string(steps) +
           " --set train.batch=16 --set model.horizon=8 --set model.planner_d_model=32 --set model.critic_d_model=32"
           " --set train.checkpoint_every=1 --set train.log_every=2 --set model.ranking_critic=clean"
           " --set train.resample_penalties=true";  // the penalty redraws' stream must resume too
  }

  static testing::TempDir* dir_;
};

testing::TempDir* KillAndResume::dir_ = nullptr;

std::string Latest(const fs::path& seed_dir) {
  std::string name = core::ReadFile(seed_dir / "checkpoints" / "latest");
  while (!name.empty() && std::isspace(static_cast<unsigned char>(name.back()))) name.pop_back();
  return (seed_dir / "checkpoints" / name).string();
}

nlohmann::json StateWithoutSizes(const fs::path& seed_dir) {
  nlohmann::json state = nlohmann::json::parse(core::ReadFile(fs::path(Latest(seed_dir)) / "train_state.json"));
  state.erase("files");    // byte sizes of train_state.pt, whose map order LibTorch does not fix
  state.erase("digests");  // of the same bytes
  return state;
}

TEST_F(KillAndResume, TrainKilledAnywhereResumesToTheUninterruptedRun) {
  const fs::path d = dir_->path();
  constexpr int kSteps = 60;
  const auto timed_run = [&](const fs::path& out, int steps) {
    const Clock::time_point start = Clock::now();
    EXPECT_EQ(RunToEnd(TrainArguments(out, steps), d / "straight.log"), 0);
    return std::chrono::duration<double>(Clock::now() - start).count();
  };
  const double startup = timed_run(d / "one_step", 1);  // process start, data, first step
  const double per_step = std::max(0.0, timed_run(d / "straight", kSteps) - startup) / (kSteps - 1);

  // Eight kills, each after the start-up time plus a random share (5-50 %) of the steps still to
  // go: even ones at that moment, odd ones at the next moment a temporary (checkpoint or log)
  // exists, i.e. inside a write. Then resume until the run finishes.
  core::Rng rng(17);
  int kills = 0, mid_write = 0;
  for (int attempt = 0; attempt < 8; ++attempt) {
    const KillAt when = attempt % 2 == 0 ? KillAt::kRandomTime : KillAt::kDuringWrite;
    const bool started = fs::exists(d / "killed/seed_0/checkpoints/latest");
    const int done = started ? std::stoi(fs::path(Latest(d / "killed/seed_0")).filename().string()) : 0;
    const double seconds = startup + rng.Uniform(0.05, 0.5) * per_step * (kSteps - done);
    const KillOutcome outcome = StartAndKill(TrainArguments(d / "killed", kSteps), d / "killed.log", when,
                                             std::chrono::microseconds(static_cast<int64_t>(seconds * 1e6)),
                                             d / "killed" / "seed_0");
    kills += outcome.killed ? 1 : 0;
    mid_write += outcome.mid_write ? 1 : 0;
    const std::string step = fs::exists(d / "killed/seed_0/checkpoints/latest") ? Latest(d / "killed/seed_0") : "none";
    std::cout << "[ kill     ] " << (when == KillAt::kRandomTime ? "random time " : "during write")
              << (outcome.killed ? (outcome.mid_write ? "  killed mid-write" : "  killed") : "  had finished")
              << "  latest checkpoint: " << fs::path(step).filename().string() << "\n";
  }
  std::cout << "[ kill     ] " << kills << " kills, " << mid_write << " inside a write\n";
  ASSERT_EQ(RunToEnd(TrainArguments(d / "killed", kSteps), d / "killed.log"), 0) << core::ReadFile(d / "killed.log");
  EXPECT_GE(kills, 1) << "no kill reached the child while it ran";

  const fs::path straight = d / "straight" / "seed_0";
  const fs::path killed = d / "killed" / "seed_0";
  EXPECT_EQ(fs::path(Latest(straight)).filename(), fs::path(Latest(killed)).filename());
  EXPECT_TRUE(core::ReadFile(fs::path(Latest(straight)) / "model.pt") == core::ReadFile(fs::path(Latest(killed)) / "model.pt"))
      << "final weights differ";
  EXPECT_EQ(testing::LogWithoutTimings(straight / "train_log.csv"), testing::LogWithoutTimings(killed / "train_log.csv"));
  EXPECT_EQ(StateWithoutSizes(straight), StateWithoutSizes(killed));
  EXPECT_TRUE(Temporaries(d / "killed").empty()) << Temporaries(d / "killed").front();

  // Two more steps from each: identical weights only if the optimizer states were identical.
  ASSERT_EQ(RunToEnd(TrainArguments(d / "straight", kSteps + 2), d / "straight.log"), 0);
  ASSERT_EQ(RunToEnd(TrainArguments(d / "killed", kSteps + 2), d / "killed.log"), 0);
  EXPECT_TRUE(core::ReadFile(fs::path(Latest(straight)) / "model.pt") == core::ReadFile(fs::path(Latest(killed)) / "model.pt"))
      << "weights differ two steps after the last resume: the optimizer state was not restored exactly";
}

TEST_F(KillAndResume, KilledCollectionLeavesNoDatasetAndKeepsAnEarlierOne) {
  const fs::path d = dir_->path() / "collect";
  fs::create_directories(d);
  const std::string collect = "collect --env risky-pointmass --set collect.total_steps=3000"
                              " --set collect.random_steps=200 --set sac.hidden=32 --set sac.batch=32 --out ";
  // Killed while writing its file (a temporary appears only once the data is being saved).
  const KillOutcome first = StartAndKill(collect + (d / "new.h5").string(), d / "log", KillAt::kDuringWrite,
                                         std::chrono::milliseconds(0), d);
  ASSERT_TRUE(first.killed) << "collection finished before it could be killed";
  EXPECT_FALSE(fs::exists(d / "new.h5")) << "a killed collection left a dataset";
  // An earlier complete dataset at the same path survives a killed collection byte for byte.
  fs::copy_file(dir_->path() / "pm.h5", d / "kept.h5");
  const std::string before = core::ReadFile(d / "kept.h5");
  const KillOutcome second = StartAndKill(collect + (d / "kept.h5").string(), d / "log", KillAt::kRandomTime,
                                          std::chrono::milliseconds(300), d);
  ASSERT_TRUE(second.killed);
  EXPECT_TRUE(core::ReadFile(d / "kept.h5") == before) << "the earlier dataset changed";
  // The next collection to that path removes what the killed one left and writes a whole file.
  ASSERT_EQ(RunToEnd("collect --env risky-pointmass --set collect.total_steps=300 --set collect.random_steps=200"
                     " --set sac.hidden=32 --set sac.batch=32 --out " + (d / "new.h5").string(),
                     d / "log"),
            0);
  EXPECT_TRUE(Temporaries(d).empty()) << Temporaries(d).front();
  EXPECT_EQ(RunToEnd("data info " + (d / "new.h5").string(), d / "log"), 0);
}

TEST_F(KillAndResume, KilledEvaluationLeavesEarlierResultsIntact) {
  const fs::path d = dir_->path();
  const fs::path run = d / "eval_run";
  ASSERT_EQ(RunToEnd(TrainArguments(run, 4), d / "eval.log"), 0);
  const std::string eval = "eval --run " + run.string() + " --env risky-pointmass --steps 2 --candidates 2";
  // Earlier results: risk `mean`. The killed evaluations are of other risks and must not touch them.
  ASSERT_EQ(RunToEnd(eval + " --risk mean --episodes 2", d / "eval.log"), 0);
  const std::string earlier = core::ReadFile(run / "eval" / "mean.json");
  const std::string earlier_episodes = core::ReadFile(run / "eval" / "mean_episodes.csv");
  for (int attempt = 0; attempt < 4; ++attempt) {
    const KillOutcome outcome =
        StartAndKill(eval + " --risk cvar:0.1,upper:0.1 --no-reference --episodes 20", d / "eval.log",
                     attempt % 2 == 0 ? KillAt::kRandomTime : KillAt::kDuringWrite,
                     std::chrono::milliseconds(300 * (attempt + 1)), run);
    std::cout << "[ kill     ] eval " << (outcome.killed ? (outcome.mid_write ? "killed mid-write" : "killed") : "had finished")
              << "\n";
    EXPECT_EQ(core::ReadFile(run / "eval" / "mean.json"), earlier) << "earlier results changed";
    EXPECT_EQ(core::ReadFile(run / "eval" / "mean_episodes.csv"), earlier_episodes);
    // Whatever the kill interrupted, every results file there is is whole.
    for (const char* name : {"cvar_0.1.json", "upper_0.1.json"}) {
      if (!fs::exists(run / "eval" / name)) continue;
      const nlohmann::json j = nlohmann::json::parse(core::ReadFile(run / "eval" / name), nullptr, false);
      ASSERT_FALSE(j.is_discarded()) << name << " is half-written";
      EXPECT_EQ(j.at("per_seed").size(), 1U);
      EXPECT_EQ(j.at("episodes").get<int>(), 20);
    }
  }
  // Run again to the end: nothing the kills left remains.
  ASSERT_EQ(RunToEnd(eval + " --risk cvar:0.1,upper:0.1 --no-reference --episodes 20", d / "eval.log"), 0);
  EXPECT_TRUE(Temporaries(run).empty()) << Temporaries(run).front();
}

}  // namespace
}  // namespace rsd
