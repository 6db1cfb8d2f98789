#include "rsd/eval/metrics.h"

#include "test_util.h"

namespace rsd::eval {
namespace {

EpisodeRecord Episode(double ret, int length, int violations, int penalties, bool terminated,
                      bool reached_goal = false) {
  EpisodeRecord e;
  e.reached_goal = reached_goal;
  e.episode_return = ret;
  e.length = length;
  e.violations = violations;
  e.penalties = penalties;
  e.terminated = terminated;
  return e;
}

// Ten episodes with returns −1 … −10: CVaR_0.1 is the single worst (−10), median −5.5, mean −5.5.
// Episodes 1–3 reach the goal, 4–5 terminate without it (a fall), 6–10 run out of time.
TEST(EvalMetrics, HandComputedEpisodes) {
  std::vector<EpisodeRecord> episodes;
  for (int i = 1; i <= 10; ++i) episodes.push_back(Episode(-i, 10 * i, i % 2, i == 10 ? 1 : 0, i <= 5, i <= 3));
  const EpisodeMetrics m = ComputeMetrics(episodes);
  EXPECT_DOUBLE_EQ(m.mean, -5.5);
  EXPECT_DOUBLE_EQ(m.median, -5.5);
  EXPECT_DOUBLE_EQ(m.cvar, -10.0);
  EXPECT_DOUBLE_EQ(m.violations, 0.5);
  EXPECT_DOUBLE_EQ(m.penalties, 0.1);
  EXPECT_DOUBLE_EQ(m.length, 55.0);
  EXPECT_DOUBLE_EQ(m.goal_reached, 0.3);
  EXPECT_DOUBLE_EQ(m.fell, 0.2);
  EXPECT_DOUBLE_EQ(m.timed_out, 0.5);
  const nlohmann::json j = ToJson(m);
  EXPECT_FALSE(j.contains("success")) << "'success' was the termination rate, i.e. the fall rate on hopper";
  EXPECT_DOUBLE_EQ(j.at("fell").get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(j.at("cvar_0.1").get<double>(), -10.0);
  EXPECT_EQ(j.at("episodes").get<int>(), 10);
}

TEST(EvalMetrics, AggregateIsMeanAndSampleStdOverSeeds) {
  EpisodeMetrics a, b;
  a.mean = -4;
  b.mean = -6;
  a.cvar = -9;
  b.cvar = -11;
  const SeedAggregate agg = Aggregate({a, b});
  EXPECT_DOUBLE_EQ(agg.mean.mean, -5.0);
  EXPECT_DOUBLE_EQ(agg.mean.std, std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(agg.cvar.mean, -10.0);
  const nlohmann::json j = ToJson(agg);
  EXPECT_DOUBLE_EQ(j.at("mean").at("std").get<double>(), std::sqrt(2.0));
  EXPECT_EQ(j.at("seeds").get<int>(), 2);
}

}  // namespace
}  // namespace rsd::eval
