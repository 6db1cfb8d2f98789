#include "rsd/data/returns.h"

#include "test_util.h"

namespace rsd::data {
namespace {

// Two episodes: rows 0-2 end in a terminal, rows 3-4 are cut by a time limit.
OfflineDataset TwoEpisodes() {
  OfflineDataset d;
  d.obs_dim = 1;
  d.act_dim = 1;
  d.rewards = {1, 2, 3, 10, 20};
  d.terminals = {0, 0, 1, 0, 0};
  d.timeouts = {0, 0, 0, 0, 1};
  d.observations = {0, 1, 2, 3, 4};
  d.actions = {0, 0, 0, 0, 0};
  return d;
}

TEST(Returns, HandComputedEpisodesIncludingTruncation) {
  const std::vector<double> r = DiscountedReturnsToGo(TwoEpisodes(), 0.5);
  // Terminal episode: R_2 = 3, R_1 = 2 + 0.5·3, R_0 = 1 + 0.5·3.5.
  EXPECT_DOUBLE_EQ(r[2], 3.0);
  EXPECT_DOUBLE_EQ(r[1], 3.5);
  EXPECT_DOUBLE_EQ(r[0], 2.75);
  // Truncated episode restarts at row 3 and stops at the last stored reward (no bootstrap).
  EXPECT_DOUBLE_EQ(r[4], 20.0);
  EXPECT_DOUBLE_EQ(r[3], 20.0);
}

TEST(Returns, UnflaggedCutInReplayBufferSplitsEpisodes) {
  OfflineDataset d = TwoEpisodes();
  d.timeouts = {0, 0, 0, 0, 0};
  d.terminals = {0, 0, 0, 0, 0};
  d.next_observations = {1, 2, 99, 4, 5};  // row 2's successor is not row 3
  ASSERT_EQ(d.Episodes().size(), 2U);
  EXPECT_DOUBLE_EQ(DiscountedReturnsToGo(d, 1.0)[0], 6.0);
}

TEST(Returns, ScaleMapsToUnitInterval) {
  const ReturnScale s = ReturnScale::Fit({-50, 0, 150});
  EXPECT_DOUBLE_EQ(s.ToUnit(-50), -1.0);
  EXPECT_DOUBLE_EQ(s.ToUnit(150), 1.0);
  EXPECT_DOUBLE_EQ(s.FromUnit(s.ToUnit(12.5)), 12.5);
  RSD_EXPECT_ERROR(DiscountedReturnsToGo(TwoEpisodes(), 1.5), "gamma");
}

}  // namespace
}  // namespace rsd::data
