#include "rsd/envs/point_mass.h"

#include <cmath>

#include "rsd/envs/vector_env.h"
#include "test_util.h"

namespace rsd::envs {
namespace {

TEST(RiskyPointMass, SpecAndResetRule) {
  RiskyPointMass env;
  EXPECT_EQ(env.spec().obs_dim, 4);
  EXPECT_EQ(env.spec().act_dim, 2);
  EXPECT_DOUBLE_EQ(env.spec().act_high, 0.1);
  for (uint64_t seed = 0; seed < 500; ++seed) {
    const std::vector<double> obs = env.Reset(seed);
    EXPECT_GE(obs[0], 0.1);
    EXPECT_LE(obs[0], 0.9);
    EXPECT_GE(obs[1], 0.1);
    EXPECT_LE(obs[1], 0.9);
    EXPECT_FALSE(env.InDisk(obs[0], obs[1])) << seed;
    EXPECT_DOUBLE_EQ(obs[2], 0.1);
    EXPECT_DOUBLE_EQ(obs[3], 0.1);
  }
}

TEST(RiskyPointMass, RewardUsesThePreMovePositionAndActionsAreClipped) {
  RiskyPointMass env;
  env.Reset(0);
  env.SetState({0.9, 0.9});
  const StepResult r = env.Step({1.0, -0.05});  // dx clipped to 0.1
  EXPECT_NEAR(r.reward, -std::hypot(0.8, 0.8) - 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(r.obs[0], 1.0);  // 0.9 + 0.1, at the wall
  EXPECT_DOUBLE_EQ(r.obs[1], 0.85);
  EXPECT_FALSE(r.risky);
  const StepResult wall = env.Step({0.1, 0.0});
  EXPECT_DOUBLE_EQ(wall.obs[0], 1.0);  // clipped to the arena
}

TEST(RiskyPointMass, DiskEdgeIsInside) {
  RiskyPointMass env;
  env.Reset(0);
  // The boundary is inside (squared distance ≤ r²); 0.8 itself is 0.3 + 4e-17 from the centre in
  // binary floating point, so probe a hair either side of the circle.
  EXPECT_TRUE(env.InDisk(0.5, 0.8 - 1e-12));
  EXPECT_TRUE(env.InDisk(0.8 - 1e-12, 0.5));
  EXPECT_FALSE(env.InDisk(0.5, 0.8 + 1e-9));
  env.SetState({0.5, 0.8 - 1e-12});
  const StepResult inside = env.Step({0.0, 0.1});
  EXPECT_TRUE(inside.risky);  // the pre-move position decides
  EXPECT_DOUBLE_EQ(inside.penalty_shift, -50.0);  // recorded whether or not the penalty fired
  const StepResult outside = env.Step({0.0, 0.0});
  EXPECT_FALSE(outside.risky);  // now at y = 0.9
  EXPECT_DOUBLE_EQ(outside.penalty_shift, 0.0);
}

TEST(RiskyPointMass, GoalTerminatesAndTimeLimitTruncates) {
  RiskyPointMass env;
  env.Reset(1);
  env.SetState({0.12, 0.13});  // distance 0.036 < 0.05
  const StepResult r = env.Step({0.0, 0.0});
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  PointMassOptions short_episode;
  short_episode.max_steps = 3;
  RiskyPointMass timed(short_episode);
  timed.Reset(2);
  timed.SetState({0.9, 0.9});
  EXPECT_FALSE(timed.Step({0, 0}).truncated);
  EXPECT_FALSE(timed.Step({0, 0}).truncated);
  const StepResult last = timed.Step({0, 0});
  EXPECT_TRUE(last.truncated);
  EXPECT_FALSE(last.terminated);
}

// 20,000 steps at the disk centre: the penalty count is Binomial(20000, 0.1), mean 2000, SD 42.4;
// ±5 SD (±212) bounds it. Every penalised step pays exactly −50 on top of the base reward.
TEST(RiskyPointMass, PenaltyFrequencyIsBinomial) {
  RiskyPointMass env;
  env.Reset(3);
  int penalties = 0;
  const int n = 20000;
  const double base = -std::hypot(0.4, 0.4) - 0.1;
  for (int i = 0; i < n; ++i) {
    env.SetState({0.5, 0.5});
    const StepResult r = env.Step({0, 0});
    ASSERT_TRUE(r.risky);
    penalties += r.penalized ? 1 : 0;
    EXPECT_NEAR(r.reward, r.penalized ? base - 50 : base, 1e-12);
  }
  EXPECT_NEAR(penalties, 2000, 212);
}

TEST(VectorEnv, SameSeedSameRolloutsAndIndependentCopies) {
  core::Config config;
  VectorEnv a("risky-pointmass", config, 8), b("risky-pointmass", config, 8), c("risky-pointmass", config, 3);
  const auto oa = a.Reset(42), ob = b.Reset(42), oc = c.Reset(42);
  EXPECT_EQ(oa, ob);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(oa[i], oc[i]);  // copy i does not depend on the batch size
  EXPECT_NE(oa[0], oa[1]);
  const std::vector<std::vector<double>> actions(8, {-0.05, -0.05});
  for (int t = 0; t < 30; ++t) {
    const auto ra = a.Step(actions), rb = b.Step(actions);
    for (int i = 0; i < 8; ++i) {
      EXPECT_EQ(ra[i].obs, rb[i].obs);
      EXPECT_EQ(ra[i].reward, rb[i].reward);
    }
  }
  RSD_EXPECT_ERROR(VectorEnv("no-such-env", config, 1), "registered: risky-pointmass");
}

}  // namespace
}  // namespace rsd::envs
