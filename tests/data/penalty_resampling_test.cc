#include "rsd/data/penalty_resampling.h"

#include <cmath>
#include <map>

#include "rsd/data/returns.h"
#include "rsd/data/window_sampler.h"
#include "test_util.h"

namespace rsd::data {
namespace {

// Episode A: rows 0–4 (terminal at 4), reward −1 each, rows 1 and 3 risky, row 3's penalty fired
// (−1 − 10). Episode B: rows 5–6, row 5 risky, not fired. Shift −10 on every risky row.
OfflineDataset TwoEpisodesWithPenalties() {
  OfflineDataset d;
  d.obs_dim = 1;
  d.act_dim = 1;
  d.rewards = {-1, -1, -1, -11, -1, -1, -1};
  d.terminals = {0, 0, 0, 0, 1, 0, 0};
  d.timeouts = {0, 0, 0, 0, 0, 0, 1};
  d.observations = {0, 1, 2, 3, 4, 5, 6};
  d.actions = {0, 0, 0, 0, 0, 0, 0};
  d.infos["risky"] = {0, 1, 0, 1, 0, 1, 0};
  d.infos["penalized"] = {0, 0, 0, 1, 0, 0, 0};
  d.infos["penalty_shift"] = {0, -10, 0, -10, 0, -10, 0};
  return d;
}

constexpr double kGamma = 0.5;
constexpr double kBase0 = -1 - 0.5 - 0.25 - 0.125 - 0.0625;  // B_0: row 0's return, no penalty

TEST(PenaltyResampler, BaseAndWorstReturnsByHandAndNoCrossingEpisodes) {
  const OfflineDataset d = TwoEpisodesWithPenalties();
  const PenaltyResampler r = PenaltyResampler::Fit(d, kGamma, NAN);
  EXPECT_EQ(r.risky_rows(), 3);
  EXPECT_EQ(r.penalized_rows(), 1);
  EXPECT_DOUBLE_EQ(r.probability(), 1.0 / 3.0);  // the data's own rate
  EXPECT_DOUBLE_EQ(r.BaseReturn(0), kBase0);
  // The stored return is B_0 plus the one penalty that fired (row 3, three steps ahead).
  EXPECT_DOUBLE_EQ(DiscountedReturnsToGo(d, kGamma)[0], kBase0 + 0.125 * -10);
  EXPECT_DOUBLE_EQ(r.WorstReturn(0), kBase0 + (0.5 + 0.125) * -10);
  // Row 4 ends episode A: episode B's risky row 5 must not leak into it.
  EXPECT_DOUBLE_EQ(r.WorstReturn(4), -1.0);
  EXPECT_DOUBLE_EQ(r.WorstReturn(5), -1 - 10 + 0.5 * -1);
}

TEST(PenaltyResampler, DrawsFollowTheBernoulliLawOfEachRiskyRow) {
  const PenaltyResampler r = PenaltyResampler::Fit(TwoEpisodesWithPenalties(), kGamma, 0.25);
  // From row 0 the penalties at rows 1 (weight 0.5) and 3 (0.125) fire independently, p = 0.25:
  // four outcomes with probabilities 0.5625, 0.1875, 0.1875, 0.0625.
  const std::map<double, double> law = {{kBase0, 0.5625},
                                        {kBase0 - 5.0, 0.1875},
                                        {kBase0 - 1.25, 0.1875},
                                        {kBase0 - 6.25, 0.0625}};
  core::Rng rng(11);
  constexpr int kDraws = 40000;
  std::map<double, int> counts;
  for (int i = 0; i < kDraws; ++i) ++counts[r.SampleReturn(0, rng)];
  ASSERT_EQ(counts.size(), law.size()) << "a draw fell outside the four possible returns";
  for (const auto& [value, p] : law) {
    // Each count is Binomial(kDraws, p): 5 standard deviations keeps a false failure below 1e-6.
    const double sd = std::sqrt(kDraws * p * (1 - p));
    EXPECT_NEAR(counts[value], kDraws * p, 5 * sd) << "return " << value;
  }
  // p = 0 never fires, p = 1 always does.
  core::Rng again(3);
  EXPECT_DOUBLE_EQ(PenaltyResampler::Fit(TwoEpisodesWithPenalties(), kGamma, 0.0).SampleReturn(0, again), kBase0);
  EXPECT_DOUBLE_EQ(PenaltyResampler::Fit(TwoEpisodesWithPenalties(), kGamma, 1.0).SampleReturn(0, again),
                   r.WorstReturn(0));
}

TEST(PenaltyResampler, WindowSamplerDrawsFreshReturnsOnlyWhenAsked) {
  const OfflineDataset d = TwoEpisodesWithPenalties();
  const std::vector<double> rtg = DiscountedReturnsToGo(d, kGamma);
  const Normalizer norm = Normalizer::Fit(d.observations, 1);
  WindowSampler plain(d, 2, rtg, norm, 5);
  WindowSampler redrawn(d, 2, rtg, norm, 5);
  redrawn.ResamplePenalties(PenaltyResampler::Fit(d, kGamma, 1.0));
  const PlanBatch a = plain.Sample(64);
  const PlanBatch b = redrawn.Sample(64);
  ASSERT_EQ(a.rows, b.rows);  // the same rows: resampling draws after the rows are chosen
  const PenaltyResampler all_fire = PenaltyResampler::Fit(d, kGamma, 1.0);
  for (int i = 0; i < 64; ++i) {
    EXPECT_FLOAT_EQ(a.returns[i].item<float>(), static_cast<float>(rtg[a.rows[i]]));
    EXPECT_FLOAT_EQ(b.returns[i].item<float>(), static_cast<float>(all_fire.WorstReturn(b.rows[i])));
  }
}

TEST(PenaltyResampler, MissingColumnsAndInconsistentFlagsAreExplained) {
  OfflineDataset d = TwoEpisodesWithPenalties();
  d.infos.erase("penalty_shift");
  RSD_EXPECT_ERROR(PenaltyResampler::Fit(d, kGamma, NAN), "infos/penalty_shift");
  d = TwoEpisodesWithPenalties();
  d.infos["penalized"][2] = 1;
  RSD_EXPECT_ERROR(PenaltyResampler::Fit(d, kGamma, NAN), "row 2 is penalized but not risky");
  d = TwoEpisodesWithPenalties();
  d.infos["risky"].assign(7, 0);
  d.infos["penalized"].assign(7, 0);
  RSD_EXPECT_ERROR(PenaltyResampler::Fit(d, kGamma, NAN), "no risky rows");
}

}  // namespace
}  // namespace rsd::data
