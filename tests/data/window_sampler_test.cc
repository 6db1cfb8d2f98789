#include "rsd/data/window_sampler.h"

#include <torch/torch.h>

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

}  // namespace
}  // namespace rsd::data
