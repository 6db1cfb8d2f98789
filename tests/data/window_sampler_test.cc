#include "rsd/data/window_sampler.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include "rsd/core/error.h"
#include "rsd/core/rng.h"
#include "rsd/data/returns.h"
#include "test_util.h"

namespace rsd::data {
namespace {

// Property: over random datasets, every frame of every window belongs to the window's episode, the
// frames advance one step at a time until the episode's last state, and then repeat it.
TEST(WindowSampler, NeverCrossesAnEpisode) {
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const OfflineDataset d = testing::RandomEpisodes(seed, 12, 15);
    // Identity normalization keeps the (episode, step) encoding readable.
    const Normalizer identity(std::vector<float>(d.obs_dim, 0.0F), std::vector<float>(d.obs_dim, 1.0F));
    WindowSampler sampler(d, 8, DiscountedReturnsToGo(d, 0.99), identity, seed);
    const PlanBatch b = sampler.Sample(64);
    for (int64_t i = 0; i < 64; ++i) {
      const int64_t t = b.rows[i];
      const float episode = d.Observation(t)[0];
      const float start = d.Observation(t)[1];
      const int64_t last_step = sampler.EpisodeEnd(t) - 1 - t + static_cast<int64_t>(start);
      for (int64_t h = 0; h <= 8; ++h) {
        EXPECT_EQ(b.plan[i][h][0].item<float>(), episode) << "seed " << seed << " row " << t;
        const float expected = static_cast<float>(std::min<int64_t>(start + h, last_step));
        EXPECT_EQ(b.plan[i][h][1].item<float>(), expected) << "seed " << seed << " h " << h;
      }
      EXPECT_EQ(b.has_next[i].item<float>(), t + 1 < sampler.EpisodeEnd(t) ? 1.0F : 0.0F);
    }
  }
}

TEST(WindowSampler, BatchHoldsStateReturnAndAction) {
  const OfflineDataset d = testing::RandomEpisodes(3, 4, 10);
  const std::vector<double> rtg = DiscountedReturnsToGo(d, 0.99);
  const Normalizer n = Normalizer::Fit(d.observations, d.obs_dim);
  WindowSampler sampler(d, 4, rtg, n, 1);
  const PlanBatch b = sampler.Gather({0, 5});
  EXPECT_TRUE(torch::equal(b.state, b.plan.select(1, 0)));
  EXPECT_FLOAT_EQ(b.returns[1].item<float>(), static_cast<float>(rtg[5]));
  EXPECT_FLOAT_EQ(b.action[1][1].item<float>(), d.Action(5)[1]);
  EXPECT_EQ(b.plan.sizes(), (std::vector<int64_t>{2, 5, d.obs_dim}));
}

TEST(WindowSampler, SameSeedSameRows) {
  const OfflineDataset d = testing::RandomEpisodes(1, 5, 10);
  const Normalizer n = Normalizer::Fit(d.observations, d.obs_dim);
  WindowSampler a(d, 4, DiscountedReturnsToGo(d, 0.99), n, 9);
  WindowSampler b(d, 4, DiscountedReturnsToGo(d, 0.99), n, 9);
  EXPECT_EQ(a.Sample(32).rows, b.Sample(32).rows);
}

// Random 0/1 flags per row, about `rate` of them set.
std::vector<float> RandomFlags(int64_t rows, double rate, uint64_t seed) {
  core::Rng rng(seed);
  std::vector<float> flags(rows);
  for (float& f : flags) f = rng.Bernoulli(rate) ? 1.0F : 0.0F;
  return flags;
}

// Property: a window is flagged exactly when one of the rows it shows (t … min(t + H, end − 1),
// never the next episode's) is flagged — checked against a direct scan on random datasets.
TEST(WindowSampler, FlaggedWindowsAreThoseShowingAFlaggedRow) {
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const OfflineDataset d = testing::RandomEpisodes(seed, 12, 15);
    const int horizon = 6;
    WindowSampler sampler(d, horizon, DiscountedReturnsToGo(d, 0.99), Normalizer::Fit(d.observations, d.obs_dim),
                          seed);
    const std::vector<float> flags = RandomFlags(d.size(), 0.04, seed + 100);
    sampler.EmphasizeFlaggedWindows(flags, 0.5);
    std::vector<int64_t> expected;
    for (int64_t t = 0; t < d.size(); ++t) {
      const int64_t last = std::min<int64_t>(t + horizon, sampler.EpisodeEnd(t) - 1);
      bool any = false;
      for (int64_t r = t; r <= last; ++r) any = any || flags[r] != 0.0F;
      if (any) expected.push_back(t);
    }
    EXPECT_EQ(sampler.flagged_windows(), expected) << "seed " << seed;
  }
}

// Property: with fraction f a sampled window is flagged with probability f + (1 − f)·q, q the
// flagged share of rows (uniform draws hit them too). 20,000 draws: binomial σ ≤ 0.0036; 4σ bound.
TEST(WindowSampler, EmphasizedBatchesHoldTheAskedFraction) {
  const OfflineDataset d = testing::RandomEpisodes(5, 40, 25);
  WindowSampler sampler(d, 4, DiscountedReturnsToGo(d, 0.99), Normalizer::Fit(d.observations, d.obs_dim), 3);
  sampler.EmphasizeFlaggedWindows(RandomFlags(d.size(), 0.01, 7), 0.3);
  const std::vector<int64_t>& flagged = sampler.flagged_windows();
  ASSERT_FALSE(flagged.empty());
  const double q = static_cast<double>(flagged.size()) / static_cast<double>(d.size());
  const double p = 0.3 + 0.7 * q;
  int64_t hits = 0;
  const int n = 20000;
  for (int i = 0; i < n / 500; ++i) {
    for (int64_t row : sampler.SampleEmphasized(500).rows) {
      hits += std::binary_search(flagged.begin(), flagged.end(), row) ? 1 : 0;
    }
  }
  const double sigma = std::sqrt(p * (1 - p) / n);
  EXPECT_NEAR(static_cast<double>(hits) / n, p, 4 * sigma) << "q = " << q;
  // Plain Sample() ignores the emphasis: flagged share ≈ q.
  hits = 0;
  for (int64_t row : sampler.Sample(n).rows) hits += std::binary_search(flagged.begin(), flagged.end(), row) ? 1 : 0;
  EXPECT_NEAR(static_cast<double>(hits) / n, q, 4 * std::sqrt(q * (1 - q) / n));
}

// Frame flags follow the frames: frame h of the window at t carries row min(t + h, last)'s flag.
TEST(WindowSampler, FrameFlagsFollowTheFrames) {
  const OfflineDataset d = testing::RandomEpisodes(2, 6, 10);
  WindowSampler sampler(d, 8, DiscountedReturnsToGo(d, 0.99), Normalizer::Fit(d.observations, d.obs_dim), 1);
  EXPECT_FALSE(sampler.Gather({0}).frame_flags.defined());
  const std::vector<float> flags = RandomFlags(d.size(), 0.3, 11);
  sampler.SetFrameFlags(flags);
  std::vector<int64_t> rows(d.size());
  for (int64_t t = 0; t < d.size(); ++t) rows[t] = t;
  const PlanBatch b = sampler.Gather(rows);
  ASSERT_EQ(b.frame_flags.sizes(), (std::vector<int64_t>{d.size(), 9}));
  for (int64_t t = 0; t < d.size(); ++t) {
    for (int64_t h = 0; h <= 8; ++h) {
      const int64_t source = std::min<int64_t>(t + h, sampler.EpisodeEnd(t) - 1);
      ASSERT_EQ(b.frame_flags[t][h].item<float>(), flags[source]) << "row " << t << " frame " << h;
    }
  }
}

TEST(WindowSampler, EmphasisNeedsAFlaggedWindow) {
  const OfflineDataset d = testing::RandomEpisodes(2, 3, 10);
  WindowSampler sampler(d, 4, DiscountedReturnsToGo(d, 0.99), Normalizer::Fit(d.observations, d.obs_dim), 1);
  EXPECT_THROW(sampler.EmphasizeFlaggedWindows(std::vector<float>(d.size(), 0.0F), 0.5), Error);
  EXPECT_THROW(sampler.EmphasizeFlaggedWindows(std::vector<float>(d.size(), 1.0F), 1.5), Error);
  EXPECT_THROW(sampler.EmphasizeFlaggedWindows(std::vector<float>(3, 1.0F), 0.5), Error);
}

}  // namespace
}  // namespace rsd::data
