#include "rsd/agents/behavior/scripted_paths.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "rsd/agents/behavior/collector.h"
#include "rsd/core/error.h"
#include "rsd/envs/point_mass.h"

namespace rsd::agents {
namespace {

struct PathTrace {
  std::vector<double> x, y;
  bool reached_goal = false;
  int steps = 0;
};

// Follows the noiseless controller from (x0, y0) on the default task until the goal or 100 steps.
PathTrace Follow(ScriptedPath path, double x0, double y0, double margin = 0.05) {
  const envs::PointMassOptions task;
  envs::RiskyPointMass env(task);
  env.SetState({x0, y0, task.goal_x, task.goal_y});
  PathTrace trace;
  for (int t = 0; t < task.max_steps; ++t) {
    const std::vector<double> xy = env.Position();
    trace.x.push_back(xy[0]);
    trace.y.push_back(xy[1]);
    const std::array<double, 2> a = ScriptedAction(task, path, margin, xy[0], xy[1]);
    const envs::StepResult r = env.Step({a[0], a[1]});
    trace.steps = t + 1;
    if (r.terminated) {
      trace.reached_goal = true;
      break;
    }
  }
  return trace;
}

double ClosestToDisk(const PathTrace& trace) {
  const envs::PointMassOptions task;
  double closest = 1e9;
  for (size_t i = 0; i < trace.x.size(); ++i) {
    closest = std::min(closest, std::hypot(trace.x[i] - task.disk_x, trace.y[i] - task.disk_y));
  }
  return closest;
}

// From every start on a grid outside the disk, both detours reach the goal within the time limit
// without a single position in the disk: the grown disk's tangent points and edge steps keep at
// least half the margin between the path and the disk (a chord of the grown edge cuts in by
// step² / 8R ≈ 0.007 < 0.025).
TEST(ScriptedPaths, DetoursReachTheGoalFromEveryStartWithoutEnteringTheDisk) {
  const envs::PointMassOptions task;
  int starts = 0;
  for (double x0 = 0.1; x0 <= 0.9 + 1e-9; x0 += 0.05) {
    for (double y0 = 0.1; y0 <= 0.9 + 1e-9; y0 += 0.05) {
      if (std::hypot(x0 - task.disk_x, y0 - task.disk_y) <= task.disk_radius + 0.05) continue;
      ++starts;
      for (ScriptedPath path : {ScriptedPath::kClockwise, ScriptedPath::kCounterClockwise}) {
        const PathTrace trace = Follow(path, x0, y0);
        EXPECT_TRUE(trace.reached_goal) << ScriptedPathName(path) << " from " << x0 << ", " << y0;
        EXPECT_GT(ClosestToDisk(trace), task.disk_radius + 0.025) << ScriptedPathName(path) << " from " << x0 << ", "
                                                                  << y0;
      }
    }
  }
  EXPECT_GT(starts, 100);
}

// From (0.9, 0.9) the straight path runs down the diagonal through the disk's centre at full speed
// (0.1 per coordinate per step: 8 moves to the goal, and the ninth step, taken there, ends the
// episode: the task checks the goal before the move), and the two detours go round opposite sides: clockwise
// passes the disk's right (x > 0.8 where it crosses y = 0.5), counter-clockwise its top (y > 0.8
// where it crosses x = 0.5), each in more steps than the straight path.
TEST(ScriptedPaths, TheThreePathsFromTheFarCornerCrossOrGoRoundOppositeSides) {
  const PathTrace straight = Follow(ScriptedPath::kStraight, 0.9, 0.9);
  ASSERT_TRUE(straight.reached_goal);
  EXPECT_EQ(straight.steps, 9);
  for (size_t i = 0; i < straight.x.size(); ++i) EXPECT_NEAR(straight.x[i], straight.y[i], 1e-12);
  EXPECT_LT(ClosestToDisk(straight), 0.1);

  const PathTrace clockwise = Follow(ScriptedPath::kClockwise, 0.9, 0.9);
  const PathTrace counter = Follow(ScriptedPath::kCounterClockwise, 0.9, 0.9);
  auto x_where_y_crosses_half = [](const PathTrace& t) {
    for (size_t i = 1; i < t.y.size(); ++i) {
      if (t.y[i - 1] >= 0.5 && t.y[i] < 0.5) return t.x[i];
    }
    return -1.0;
  };
  auto y_where_x_crosses_half = [](const PathTrace& t) {
    for (size_t i = 1; i < t.x.size(); ++i) {
      if (t.x[i - 1] >= 0.5 && t.x[i] < 0.5) return t.y[i];
    }
    return -1.0;
  };
  EXPECT_GT(x_where_y_crosses_half(clockwise), 0.8);
  EXPECT_GT(y_where_x_crosses_half(counter), 0.8);
  EXPECT_GT(clockwise.steps, straight.steps);
  EXPECT_GT(counter.steps, straight.steps);
}

// The appended episodes: whole episodes after the buffer's last row, the drawn path shares near
// their probabilities, penalties only where the straight paths cross the disk (the detours' risky
// steps come from the action noise alone: a few at most), the recipe in the metadata; the same
// seed gives the same rows, another seed others.
TEST(ScriptedPaths, AppendedEpisodesAreWholeSeededAndOnlyTheStraightOnesPayPenalties) {
  core::Config config;
  ScriptedPathOptions options;
  options.episodes = 300;
  auto make = [&](uint64_t seed, ScriptedPathCounts* counts) {
    data::OfflineDataset d;
    d.obs_dim = 4;
    d.act_dim = 2;
    *counts = AppendScriptedPaths(d, "risky-pointmass", config, options, seed);
    return d;
  };
  ScriptedPathCounts counts, same_counts, other_counts;
  const data::OfflineDataset d = make(5, &counts);
  d.Validate("scripted");
  EXPECT_EQ(counts.rows, d.size());
  EXPECT_EQ(static_cast<int64_t>(d.Episodes().size()), options.episodes);
  EXPECT_TRUE(d.terminals.back() == 1 || d.timeouts.back() == 1);
  EXPECT_EQ(counts.episodes[0] + counts.episodes[1] + counts.episodes[2], options.episodes);
  // Binomial(300, 1/3): standard deviation 8.2, so ±40 is about 5σ.
  EXPECT_NEAR(counts.episodes[0], 100, 40);
  EXPECT_NEAR(counts.episodes[1], counts.episodes[2], 50);
  EXPECT_GT(counts.risky_steps[0], 5 * (counts.risky_steps[1] + counts.risky_steps[2]) + 20);
  EXPECT_GT(counts.penalties[0], 0);
  EXPECT_EQ(d.metadata.at("scripted_episodes"), "300");
  EXPECT_EQ(d.metadata.at("scripted_first_row"), "0");
  EXPECT_NE(d.metadata.at("scripted_recipe").find("straight"), std::string::npos);

  const data::OfflineDataset same = make(5, &same_counts);
  EXPECT_EQ(same.observations, d.observations);
  EXPECT_EQ(same.rewards, d.rewards);
  const data::OfflineDataset other = make(6, &other_counts);
  EXPECT_NE(other.observations, d.observations);
}

// straight_share = 0 draws no straight path; 1 draws nothing else.
TEST(ScriptedPaths, StraightShareZeroOrOneDrawsOnlyOneKind) {
  core::Config config;
  ScriptedPathOptions options;
  options.episodes = 40;
  options.straight_share = 0;
  data::OfflineDataset d;
  d.obs_dim = 4;
  d.act_dim = 2;
  EXPECT_EQ(AppendScriptedPaths(d, "risky-pointmass", config, options, 1).episodes[0], 0);
  options.straight_share = 1;
  EXPECT_EQ(AppendScriptedPaths(d, "risky-pointmass", config, options, 1).episodes[0], 40);
}

// A recipe without [scripted] reads none of its keys (its resolved config, which `rsd collect`
// records, is what it was before the option existed); bad values and other tasks are errors.
TEST(ScriptedPaths, OptionsAreReadOnlyWhenGivenAndCheckedAndOnlyForPointMass) {
  core::Config plain;
  EXPECT_EQ(ReadCollectOptions(plain).scripted.episodes, 0);
  EXPECT_EQ(plain.ResolvedToml().find("scripted"), std::string::npos);

  core::Config bad;
  bad.Override("scripted.episodes=10");
  bad.Override("scripted.straight_share=1.5");
  EXPECT_THROW(ReadScriptedPathOptions(bad), rsd::Error);
  core::Config negative;
  negative.Override("scripted.episodes=-1");
  EXPECT_THROW(ReadScriptedPathOptions(negative), rsd::Error);

  ScriptedPathOptions options;
  options.episodes = 1;
  data::OfflineDataset d;
  d.obs_dim = 113;
  d.act_dim = 8;
  core::Config config;
  EXPECT_THROW(AppendScriptedPaths(d, "risky-ant", config, options, 0), rsd::Error);
}

}  // namespace
}  // namespace rsd::agents
