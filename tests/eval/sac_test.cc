#include "rsd/agents/behavior/collector.h"
#include "rsd/data/offline_dataset.h"
#include "rsd/risk/return_metrics.h"
#include "test_util.h"

namespace rsd::agents {
namespace {

// SAC must learn on PointMass within a small budget: the mean return of its last 15 episodes
// beats that of its first 15 (uniformly random actions, which wander for the full 100 steps at a
// cost of ~ −0.6 per step) by a wide margin. Seeded, so the outcome is fixed.
TEST(Sac, ImprovesReturnOnPointMass) {
  core::Config config;
  CollectOptions o;
  o.random_steps = 500;
  o.total_steps = 4000;
  o.sac.hidden = 64;
  o.sac.batch = 128;
  o.seed = 3;
  CollectStats stats;
  const data::OfflineDataset d = CollectReplayBuffer("risky-pointmass", config, o, &stats);
  EXPECT_EQ(d.size(), 4000);
  EXPECT_EQ(d.infos.at("risky").size(), 4000U);
  ASSERT_GE(stats.episode_returns.size(), 30U);
  const std::vector<double> first(stats.episode_returns.begin(), stats.episode_returns.begin() + 15);
  const std::vector<double> last(stats.episode_returns.end() - 15, stats.episode_returns.end());
  EXPECT_GT(risk::Mean(last), risk::Mean(first) + 20.0)
      << "first " << risk::Mean(first) << " last " << risk::Mean(last);
  EXPECT_EQ(d.metadata.at("env"), "risky-pointmass");
  // Every finished episode is an episode of the dataset; a run cut by the budget adds one more.
  const size_t episodes = d.Episodes().size();
  EXPECT_TRUE(episodes == stats.episode_returns.size() || episodes == stats.episode_returns.size() + 1);
}

}  // namespace
}  // namespace rsd::agents
