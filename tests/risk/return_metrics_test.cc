#include "rsd/risk/return_metrics.h"

#include "test_util.h"

namespace rsd::risk {
namespace {

TEST(ReturnMetrics, HandComputedSet) {
  // 20 returns 1..20 in shuffled order: CVaR_0.1 = mean(1, 2) = 1.5, median = 10.5, VaR_0.1 = 2.
  std::vector<double> r;
  for (int i = 0; i < 20; ++i) r.push_back((i * 7) % 20 + 1);  // a permutation of 1..20
  const ReturnStats s = SummarizeReturns(r, 0.1);
  EXPECT_DOUBLE_EQ(s.mean, 10.5);
  EXPECT_DOUBLE_EQ(s.median, 10.5);
  EXPECT_DOUBLE_EQ(s.cvar, 1.5);
  EXPECT_DOUBLE_EQ(s.var, 2.0);
  EXPECT_EQ(s.tail_count, 2);
  EXPECT_FALSE(s.tail_clamped);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 20.0);
}

TEST(ReturnMetrics, FewEpisodesNeverNaN) {
  const ReturnStats s = SummarizeReturns({-3.0, 5.0, 1.0}, 0.1);
  EXPECT_DOUBLE_EQ(s.cvar, -3.0);  // floor(0.3) = 0 → one episode used
  EXPECT_TRUE(s.tail_clamped);
  EXPECT_DOUBLE_EQ(s.median, 1.0);
  RSD_EXPECT_ERROR(EmpiricalCvar({}, 0.1), "empty");
}

TEST(ReturnMetrics, StdIsSampleStd) {
  EXPECT_DOUBLE_EQ(StdDev({1.0, 3.0}), std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(StdDev({4.0}), 0.0);
}

}  // namespace
}  // namespace rsd::risk
