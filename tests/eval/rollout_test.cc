// eval::RunEpisodes on real Risky PointMass rollouts driven by scripted policies whose outcome is
// known: returns are the sum of the per-step rewards with penalties, violations count the steps
// spent in the disk, episodes stop at the goal or the time limit, queued action chunks run in
// order, and the metrics of an evaluation follow from its episodes (issue #17).
#include "rsd/eval/rollout.h"

#include <torch/torch.h>

#include <cmath>

#include "rsd/eval/metrics.h"
#include "test_util.h"

namespace rsd::eval {
namespace {

// Moves at full speed (0.1 per axis after the env's clip) towards the goal the observation names.
class StraightToGoal : public agents::Policy {
 public:
  at::Tensor Act(const at::Tensor& obs) override {
    const at::Tensor delta = obs.slice(1, 2, 4) - obs.slice(1, 0, 2);  // goal − position
    return delta.clamp(-0.1, 0.1);
  }
};

class StandStill : public agents::Policy {
 public:
  at::Tensor Act(const at::Tensor& obs) override { return torch::zeros({obs.size(0), 2}); }
};

// Hands out three actions per call, (+0.03, 0), (0, +0.02), (−0.01, 0), and counts its calls.
class ThreeStepChunks : public agents::Policy {
 public:
  at::Tensor Act(const at::Tensor& obs) override { return ActChunk(obs).select(1, 0); }
  at::Tensor ActChunk(const at::Tensor& obs) override {
    ++calls;
    const at::Tensor one = torch::tensor({0.03F, 0.0F, 0.0F, 0.02F, -0.01F, 0.0F}).view({1, 3, 2});
    return one.expand({obs.size(0), 3, 2}).contiguous();
  }
  int calls = 0;
};

// The pre-move reward at a position: −distance to the goal (0.1, 0.1) − 0.1.
double BaseReward(double x, double y) { return -std::hypot(0.1 - x, 0.1 - y) - 0.1; }
bool InDisk(double x, double y) { return (x - 0.5) * (x - 0.5) + (y - 0.5) * (y - 0.5) <= 0.09; }

// Standing still: an episode that starts within 0.05 of the goal ends at its first step at the
// goal (reward −d₀ − 0.1); every other one runs the 100-step limit, collects 100 × (−d₀ − 0.1)
// (starts are outside the disk, so no penalty can fire) and times out. Seed 3 holds one start of
// the first kind among its 20 ((0.142, 0.123), 0.048 from the goal).
TEST(Rollout, StandingStillTimesOutWithTheKnownReturn) {
  core::Config config;
  StandStill policy;
  const EvalRun run = RunEpisodes("risky-pointmass", config, policy, 20, 3);
  int at_goal = 0;
  int64_t steps = 0;
  for (const EpisodeRecord& e : run.episodes) {
    const bool starts_at_goal = std::hypot(0.1 - e.path_x[0], 0.1 - e.path_y[0]) < 0.05;
    const int length = starts_at_goal ? 1 : 100;
    at_goal += starts_at_goal ? 1 : 0;
    steps += length;
    ASSERT_EQ(e.path_x.size(), static_cast<size_t>(length + 1));  // the start, then one position per step
    EXPECT_EQ(e.length, length);
    EXPECT_EQ(e.violations, 0);
    EXPECT_EQ(e.terminated, starts_at_goal);
    EXPECT_EQ(e.reached_goal, starts_at_goal);
    EXPECT_NEAR(e.episode_return, length * BaseReward(e.path_x[0], e.path_y[0]), 1e-9);
  }
  EXPECT_EQ(at_goal, 1);
  const EpisodeMetrics m = ComputeMetrics(run.episodes);
  EXPECT_DOUBLE_EQ(m.goal_reached, at_goal / 20.0);
  EXPECT_DOUBLE_EQ(m.timed_out, 1.0 - at_goal / 20.0);
  EXPECT_EQ(m.fell, 0.0);
  EXPECT_EQ(run.decisions, steps);
}

// Heading straight for the goal: the bookkeeping is re-derived from the recorded path alone.
// Each episode's return is Σ_t BaseReward(p_t) − 50 · penalties over its pre-move positions, its
// violations are the steps that start inside the disk, it ends at the first position within
// 0.05 of the goal (reached_goal) and nowhere else, and penalties fire only on violating steps.
// From starts above and right of the disk the line to the goal crosses it, so violations and
// penalties both occur across the 100 episodes.
TEST(Rollout, StraightToGoalMatchesTheBookkeepingOfItsPath) {
  core::Config config;
  StraightToGoal policy;
  const EvalRun run = RunEpisodes("risky-pointmass", config, policy, 100, 5);
  int violating_episodes = 0, penalties = 0;
  for (const EpisodeRecord& e : run.episodes) {
    double base = 0;
    int violations = 0;
    for (int t = 0; t < e.length; ++t) {
      base += BaseReward(e.path_x[t], e.path_y[t]);
      violations += InDisk(e.path_x[t], e.path_y[t]) ? 1 : 0;
      const bool at_goal = std::hypot(0.1 - e.path_x[t], 0.1 - e.path_y[t]) < 0.05;
      EXPECT_EQ(at_goal, t + 1 == e.length) << "the episode must end exactly at its first goal step";
    }
    EXPECT_EQ(e.violations, violations);
    EXPECT_LE(e.penalties, e.violations);
    EXPECT_NEAR(e.episode_return, base - 50.0 * e.penalties, 1e-9);
    EXPECT_TRUE(e.terminated && e.reached_goal);  // the goal is ≤ 13 full-speed steps from anywhere
    violating_episodes += violations > 0 ? 1 : 0;
    penalties += e.penalties;
  }
  EXPECT_GT(violating_episodes, 10);
  EXPECT_GT(penalties, 0);
  const EpisodeMetrics m = ComputeMetrics(run.episodes);
  EXPECT_EQ(m.goal_reached, 1.0);
  EXPECT_EQ(m.timed_out, 0.0);
  double mean_return = 0, mean_violations = 0;
  for (const EpisodeRecord& e : run.episodes) {
    mean_return += e.episode_return / 100.0;
    mean_violations += e.violations / 100.0;
  }
  EXPECT_NEAR(m.mean, mean_return, 1e-9);
  EXPECT_NEAR(m.violations, mean_violations, 1e-12);
}

// A policy that hands out K = 3 actions per call: they run in order, one per step, and the
// policy is asked again only when an episode's queue is empty (⌈100 / 3⌉ = 34 calls for episodes
// that all run the full 100 steps together).
TEST(Rollout, QueuedActionChunksRunInOrder) {
  core::Config config;
  config.Override("env.max_steps=100");
  ThreeStepChunks policy;
  const EvalRun run = RunEpisodes("risky-pointmass", config, policy, 4, 9);
  EXPECT_EQ(policy.calls, 34);
  const double dx[3] = {0.03, 0.0, -0.01}, dy[3] = {0.0, 0.02, 0.0};
  for (const EpisodeRecord& e : run.episodes) {
    for (int t = 0; t < 6 && t + 1 < static_cast<int>(e.path_x.size()); ++t) {
      // 1e-7: the policy's actions are float32 (0.03F is 0.03 − 6.7e-10).
      EXPECT_NEAR(e.path_x[t + 1] - e.path_x[t], dx[t % 3], 1e-7) << "step " << t;
      EXPECT_NEAR(e.path_y[t + 1] - e.path_y[t], dy[t % 3], 1e-7) << "step " << t;
    }
  }
}

}  // namespace
}  // namespace rsd::eval
