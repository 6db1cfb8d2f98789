#include "rsd/agents/behavior/collector.h"

#include <cmath>
#include <limits>

#include "rsd/agents/behavior/sac.h"
#include "rsd/core/error.h"
#include "rsd/data/offline_dataset.h"
#include "rsd/risk/return_metrics.h"
#include "test_util.h"

namespace rsd::agents {
namespace {

// A small SAC run's settings: `random` uniformly random steps of `total`, networks `hidden` wide.
CollectOptions SmallRun(int64_t random, int64_t total, int64_t hidden, int64_t batch, uint64_t seed) {
  CollectOptions o;
  o.random_steps = random;
  o.total_steps = total;
  o.sac.hidden = hidden;
  o.sac.batch = batch;
  o.seed = seed;
  return o;
}

// SAC must learn on PointMass within a small budget: the mean return of its last 15 episodes
// beats that of its first 15 (uniformly random actions, which wander for the full 100 steps at a
// cost of ~ −0.6 per step) by a wide margin. Seeded, so the outcome is fixed.
TEST(Sac, ImprovesReturnOnPointMass) {
  core::Config config;
  const CollectOptions o = SmallRun(500, 4000, 64, 128, 3);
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

// Progress shaping (collect.progress_shaping) enters only what the SAC learns from: before the
// first update (all steps random) a shaped run writes the same rows as an unshaped one — rewards
// included, so the dataset holds the environment's reward — and once the SAC learns, the shaped
// rewards change its updates and so the later rows. A task without a goal refuses the option.
TEST(Sac, ProgressShapingChangesWhatTheSacLearnsNotTheRecordedRewards) {
  core::Config config;
  CollectOptions o = SmallRun(300, 300, 16, 32, 5);
  CollectOptions shaped = o;
  shaped.progress_shaping = 10.0;
  const data::OfflineDataset plain = CollectReplayBuffer("risky-pointmass", config, o);
  const data::OfflineDataset random_shaped = CollectReplayBuffer("risky-pointmass", config, shaped);
  EXPECT_EQ(random_shaped.rewards, plain.rewards);
  EXPECT_EQ(random_shaped.observations, plain.observations);
  EXPECT_NE(random_shaped.metadata.at("behavior_policy").find("progress-shaped"), std::string::npos);

  o.total_steps = shaped.total_steps = 600;
  const data::OfflineDataset learned = CollectReplayBuffer("risky-pointmass", config, o);
  const data::OfflineDataset learned_shaped = CollectReplayBuffer("risky-pointmass", config, shaped);
  EXPECT_NE(learned_shaped.actions, learned.actions);
  // Rows are still the environment's: each reward is −‖goal − pos‖ − 0.1 (plus a penalty on
  // penalised rows) of the position the row's observation holds.
  for (int64_t i = 0; i < learned_shaped.size(); ++i) {
    const float x = learned_shaped.observations[4 * i], y = learned_shaped.observations[1 + 4 * i];
    const double expected = -std::hypot(0.1 - x, 0.1 - y) - 0.1 +
                            (learned_shaped.infos.at("penalized")[i] > 0 ? -50.0 : 0.0);
    ASSERT_NEAR(learned_shaped.rewards[i], expected, 1e-5) << "row " << i;
  }

  // Unset, the option leaves the recorded recipe as it was before it existed (same file bytes).
  core::Config recipe;
  recipe.Override("collect.total_steps=3000");
  EXPECT_EQ(ReadCollectOptions(recipe).progress_shaping, 0.0);
  EXPECT_EQ(recipe.ResolvedToml().find("progress_shaping"), std::string::npos) << recipe.ResolvedToml();
  recipe.Override("collect.progress_shaping=10");
  EXPECT_EQ(ReadCollectOptions(recipe).progress_shaping, 10.0);

  core::Config hopper;
  shaped.total_steps = 10;
  shaped.random_steps = 10;
  try {
    CollectReplayBuffer("risky-hopper", hopper, shaped);
    ADD_FAILURE() << "progress shaping on a task without a goal was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("needs a task with a goal"), std::string::npos) << e.what();
  }
}

// The temperature follows the entropy target: α rises while the policy's entropy is below it and
// falls while above. A target far above any reachable entropy (+20 nats for 2 tanh-squashed
// dimensions, whose entropy is at most 2·log 2) must raise α from its initial 1; one far below
// (−20) must lower it. The unset default is SAC's −A: the same α as an explicit −2, bit for bit.
// 200 updates from the same seed on the same buffer, so only α's target differs.
TEST(Sac, TemperatureFollowsTheEntropyTarget) {
  ReplayBuffer buffer;
  buffer.obs_dim = 4;
  buffer.act_dim = 2;
  core::Rng rng(5);
  for (int i = 0; i < 256; ++i) {
    const std::vector<double> o{rng.Uniform(0, 1), rng.Uniform(0, 1), 0.1, 0.1};
    const std::vector<double> a{rng.Uniform(-0.1, 0.1), rng.Uniform(-0.1, 0.1)};
    buffer.Add(o, a, -rng.Uniform(0, 1), o, false);
  }
  const auto alpha_after = [&](double target_entropy) {
    SacOptions options;
    options.hidden = 32;
    options.target_entropy = target_entropy;
    Sac sac(4, 2, -0.1, 0.1, options, /*seed=*/7);
    core::Rng batch_rng(9);
    for (int step = 0; step < 200; ++step) sac.Update(buffer.Sample(64, batch_rng));
    return sac.alpha();
  };
  EXPECT_GT(alpha_after(20.0), 1.0);  // started at initial_alpha = 1
  EXPECT_LT(alpha_after(-20.0), 1.0);
  EXPECT_EQ(alpha_after(std::numeric_limits<double>::quiet_NaN()), alpha_after(-2.0));
}

}  // namespace
}  // namespace rsd::agents
