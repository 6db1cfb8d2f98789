// The offline baselines on tasks whose right answer is known (BASELINES.md §11): the transition
// sampler's episode rules, a one-step risky bandit that separates risk-neutral from risk-averse
// methods, CQL's conservatism on actions the data never shows, and the trainer's determinism
// and bit-exact resume.
#include <torch/special.h>
#include <torch/torch.h>

#include <nlohmann/json.hpp>

#include "rsd/agents/baselines/registry.h"
#include "rsd/agents/offline/gaussian_risk.h"
#include "rsd/agents/offline/networks.h"
#include "rsd/agents/offline/offline_trainer.h"
#include "rsd/agents/offline/transition_sampler.h"
#include "rsd/agents/rs_diffuser/trainer.h"
#include "rsd/core/atomic_file.h"
#include "rsd/core/rng.h"
#include "bandit.h"
#include "temp_dir.h"
#include "test_util.h"

namespace rsd::agents::offline {
namespace {

namespace fs = std::filesystem;

TEST(TransitionSampler, PairsStayInsideEpisodesAndOnlyTerminalsEndTheValue) {
  data::OfflineDataset d;
  d.obs_dim = 1;
  d.act_dim = 1;
  d.observations = {0, 1, 2, 10, 11, 20, 21};  // episodes: [0,1,2] timeout, [10,11] terminal, [20,21] cut
  d.actions = {-0.1F, 0.0F, 0.1F, 0.05F, -0.05F, 0.0F, 0.1F};
  d.rewards = {1, 2, 3, 4, 5, 6, 7};
  d.terminals = {0, 0, 0, 0, 1, 0, 0};
  d.timeouts = {0, 0, 1, 0, 0, 0, 0};
  TransitionSampler s(d, -0.1, 0.1);
  // Without next_observations: a timeout's and a cut episode's last rows have no successor (dropped),
  // a terminal's is kept (its s' is masked): rows 0, 1, 3, 4, 5.
  ASSERT_EQ(s.size(), 5);
  const TransitionBatch b = s.Gather({0, 1, 2, 3, 4});
  EXPECT_TRUE(torch::equal(b.obs.squeeze(1), torch::tensor({0.0F, 1.0F, 10.0F, 11.0F, 20.0F})));
  EXPECT_TRUE(torch::equal(b.next_obs.squeeze(1).slice(0, 0, 3), torch::tensor({1.0F, 2.0F, 11.0F})));
  EXPECT_EQ(b.next_obs[4].item<float>(), 21.0F);
  EXPECT_TRUE(torch::equal(b.not_done.squeeze(1), torch::tensor({1.0F, 1.0F, 1.0F, 0.0F, 1.0F})));
  // Actions normalised from [−0.1, 0.1] to [−1, 1].
  EXPECT_TRUE(torch::allclose(b.actions.squeeze(1), torch::tensor({-1.0F, 0.0F, 0.5F, -0.5F, 0.0F})));
  // With next_observations every row is a transition, and a timeout keeps d = 0.
  d.next_observations = {1, 2, 3, 11, 12, 21, 22};
  TransitionSampler with_next(d, -0.1, 0.1);
  ASSERT_EQ(with_next.size(), 7);
  EXPECT_EQ(with_next.Gather({2}).not_done.item<float>(), 1.0F);
  EXPECT_EQ(with_next.Gather({2}).next_obs.item<float>(), 3.0F);
}

// The risk-neutral CQL takes the risky arm (mean 1.7 > 1) in each of 3 training seeds, 400 steps.
// The state is constant and the actor deterministic at evaluation, so one action per seed is the
// policy. Measured: +0.090, +0.060, +0.078 (the conservative penalty keeps it near the data's
// dense centre, as it should).
TEST(Baselines, CqlTakesTheRiskyArmOfTheBandit) {
  testing::TempDir dir;
  for (uint64_t seed = 0; seed < 3; ++seed) {
    SCOPED_TRACE(seed);
    EXPECT_GT(BanditAction("cql", BanditConfig("cql", 400), seed, dir / ("cql" + std::to_string(seed))), 0.0);
  }
}

// Out-of-data actions: the data holds a ∈ [−1, −0.5] only, r = −|a + 0.75| (one step). Plain TD
// would extrapolate Q freely to a > 0; CQL's penalty must keep Q there below the data's values
// and the greedy action inside the support (a ≤ −0.4).
TEST(Baselines, CqlKeepsOutOfDataActionsBelowTheData) {
  core::Rng rng(3);
  data::OfflineDataset d;
  d.obs_dim = 1;
  d.act_dim = 1;
  for (int i = 0; i < 4000; ++i) {
    const double a = rng.Uniform(-1.0, -0.5);
    d.observations.push_back(0.0F);
    d.next_observations.push_back(0.0F);
    d.actions.push_back(static_cast<float>(a));
    d.rewards.push_back(static_cast<float>(-std::abs(a + 0.75)));
    d.terminals.push_back(1);
    d.timeouts.push_back(0);
  }
  d.metadata["act_low"] = "-1";
  d.metadata["act_high"] = "1";
  testing::TempDir dir;
  core::Config c = BanditConfig("cql", 400);
  c.Override({"cql.alpha_cql=10", "cql.lagrange_gap=10"});  // the presets' penalty
  TrainOffline(d, "cql", c, ReadOfflineTrainOptions(c), dir / "run", false);
  std::unique_ptr<OfflineAgent> agent = LoadOfflineAgent(LatestCheckpoint(dir / "run"), c);
  EXPECT_LE(agent->Act(torch::zeros({1, 1})).item<double>(), -0.4);
}

// Same seed → identical files; a run killed between checkpoints and resumed → the same weights,
// optimizer behaviour and every log row (the partial log window travels in the checkpoint).
TEST(Baselines, DeterministicAndResumeIsBitExact) {
  const data::OfflineDataset d = RiskyBandit(2, 500);
  // The last case resumes inside CQL's behaviour-cloning warm-up (steps 1–6, resumed at 4).
  for (const auto& [algo, extra] : std::vector<std::pair<std::string, std::string>>{
           {"cql", ""}, {"codac", ""}, {"oraac", ""}, {"owcpg", ""}, {"diffusion-ql", ""}, {"udac", ""},
           {"cql", "cql.bc_steps=6"}}) {
    SCOPED_TRACE(algo + " " + extra);
    testing::TempDir dir;
    core::Config c = BanditConfig(algo, 10);
    c.Override({"train.log_every=3", "train.checkpoint_every=4"});
    if (!extra.empty()) c.Override(extra);
    const OfflineTrainOptions o = ReadOfflineTrainOptions(c);
    TrainOffline(d, algo, c, o, dir / "a", false);
    TrainOffline(d, algo, c, o, dir / "b", false);
    const auto read = [&](const char* run, const char* file) { return core::ReadFile(LatestCheckpoint(dir / run) / file); };
    EXPECT_TRUE(read("a", "agent.pt") == read("b", "agent.pt")) << "same seed, different weights";
    fs::copy(dir / "a", dir / "killed", fs::copy_options::recursive);
    fs::remove_all(dir / "killed" / "checkpoints" / "00000008");
    fs::remove_all(dir / "killed" / "checkpoints" / "00000010");
    core::WriteFileAtomic(dir / "killed" / "checkpoints" / "latest", "00000004\n");
    const OfflineTrainSummary s = TrainOffline(d, algo, c, o, dir / "killed", true);
    EXPECT_EQ(s.first_step, 4);
    EXPECT_TRUE(read("a", "agent.pt") == read("killed", "agent.pt")) << "resumed weights differ";
    const auto log_without_timing = [&](const char* run) {
      std::string log = core::ReadFile(dir / run / "train_log.csv"), out;
      std::istringstream in(log);
      for (std::string line; std::getline(in, line);) out += line.substr(0, line.rfind(',')) + "\n";
      return out;
    };
    EXPECT_EQ(log_without_timing("a"), log_without_timing("killed"));
    // Optimizer state: two more steps from each give the same weights.
    c.Override("train.steps=12");
    TrainOffline(d, algo, c, ReadOfflineTrainOptions(c), dir / "a", true);
    TrainOffline(d, algo, c, ReadOfflineTrainOptions(c), dir / "killed", true);
    EXPECT_TRUE(read("a", "agent.pt") == read("killed", "agent.pt")) << "optimizer state differs after resume";
  }
}

TEST(Baselines, BadNamesAndOptionsAreErrors) {
  core::Config c;
  const AgentSpec spec{1, 1, -1.0, 1.0};
  RSD_EXPECT_ERROR(baselines::MakeBaseline("td3", spec, c, 0), "unknown");
  c.Override("codac.risk=upper:0.1");
  RSD_EXPECT_ERROR(baselines::MakeBaseline("codac", spec, c, 0), "CODAC supports");
  core::Config q;
  q.Override("cql.preset=mine");
  RSD_EXPECT_ERROR(baselines::MakeBaseline("cql", spec, q, 0), "cql.preset");
  data::OfflineDataset d = RiskyBandit(1, 10);
  d.metadata.clear();
  testing::TempDir dir;
  core::Config t = BanditConfig("cql", 2);
  RSD_EXPECT_ERROR(TrainOffline(d, "cql", t, ReadOfflineTrainOptions(t), dir / "r", false), "action bounds");
}

}  // namespace
}  // namespace rsd::agents::offline

namespace rsd::agents::offline {
namespace {

// Every baseline preset in configs/baselines/ resolves for every data quality: its keys are all
// read, its agent builds, and its budget follows the CPU protocol (BASELINES.md §9: 10k steps on
// PointMass, 50k on the MuJoCo tasks).
TEST(Baselines, EveryPresetIsValidForEveryQuality) {
  const std::filesystem::path dir = std::filesystem::path(RSD_SOURCE_DIR) / "configs" / "baselines";
  int presets = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".toml") continue;
    ++presets;
    for (const char* quality : {"medium", "expert", "mixed", ""}) {
      SCOPED_TRACE(entry.path().filename().string() + " with " + (*quality ? quality : "no") + " quality");
      core::Config config = core::Config::FromFile(entry.path());
      config.ApplyVariant("quality", quality);
      const std::string algo = config.GetString("train.algo", "");
      const OfflineTrainOptions o = ReadOfflineTrainOptions(config);
      baselines::MakeBaseline(algo, AgentSpec{4, 2, -0.1, 0.1}, config, 0);
      EXPECT_NO_THROW(config.CheckAllUsed());
      const bool pointmass = entry.path().filename().string().find("pointmass") != std::string::npos;
      EXPECT_EQ(o.steps, pointmass ? 10000 : 50000);
    }
  }
  EXPECT_EQ(presets, 30);  // CQL, CODAC, O-RAAC, OWCPG, Diffusion-QL and UDAC × PointMass, Ant, hopper, halfcheetah, walker2d
}

}  // namespace
}  // namespace rsd::agents::offline

namespace rsd::agents::offline {
namespace {

// The Gaussian CVaR that OWCPG's actor maximises equals the definition, (1/α) ∫_0^α F⁻¹(u) du of
// N(μ, σ²), integrated numerically (midpoint rule, 10^6 cells: error far below the 1e-4 tolerance).
TEST(Baselines, GaussianCvarMatchesNumericalIntegration) {
  const double mu = 1.3, sigma = 2.0;
  for (double alpha : {0.01, 0.1, 0.5, 1.0}) {
    SCOPED_TRACE(alpha);
    const int cells = 1000000;
    const at::Tensor u = (torch::arange(cells, torch::kFloat64) + 0.5) * (alpha / cells);
    const double integral = (mu + sigma * torch::special::ndtri(u)).mean().item<double>();
    const double closed = GaussianCvar(torch::full({1}, mu, torch::kFloat64), torch::full({1}, sigma * sigma, torch::kFloat64),
                                       torch::full({1}, alpha, torch::kFloat64))
                              .item<double>();
    EXPECT_NEAR(closed, integral, 1e-4 * (1 + std::abs(integral)));
  }
  EXPECT_NEAR(GaussianCvarCoefficient(torch::full({1}, 1.0, torch::kFloat64)).item<double>(), 0.0, 1e-6);  // CVaR_1 = mean
}

// OWCPG on a risky bandit: one model, conditioned on the risk level, takes the safe arm at α = 0.1
// and the risky one at α = 1, in each of 3 seeds. The risky arm pays +3 w.p. 0.9 and −2 w.p. 0.1
// (mean 2.5 > 1, σ 1.5): its Gaussian CVaR_α = 2.5 − 1.5·φ(Φ⁻¹(α))/α is below the safe arm's 1
// for α < 0.38 (−0.13 at α = 0.1), so both choices cover a wide band of the levels OWCPG trains on.
// (With the −10 arm the crossover is α ≈ 0.92: the risky band is 8 % of the training levels.)
// Behaviour actions cover [−1, 1]: with the usual N(0, 0.15²) behaviour OWCPG, which has no
// behaviour regularisation, runs to a = −1 at both levels (measured: −1.000 in 3 of 3 seeds) — the
// extrapolation BASELINES.md §4.6 expects of it, not its objective.
TEST(Baselines, OwcpgRiskLevelPicksTheBanditArm) {
  testing::TempDir dir;
  for (uint64_t seed = 0; seed < 3; ++seed) {
    SCOPED_TRACE(seed);
    const core::Config c = BanditConfig("owcpg", 2000);
    const data::OfflineDataset d = RiskyBandit(7, 5000, /*uniform_actions=*/true, /*loss=*/-2.0F);
    core::Config run = c;
    run.Override("train.seed=" + std::to_string(seed));
    const fs::path out = dir / ("owcpg" + std::to_string(seed));
    TrainOffline(d, "owcpg", run, ReadOfflineTrainOptions(run), out, false);
    std::unique_ptr<OfflineAgent> agent = LoadOfflineAgent(LatestCheckpoint(out), run);
    const double averse = agent->Act(torch::zeros({1, 1})).item<double>();
    agent->SetRisk("mean");
    const double neutral = agent->Act(torch::zeros({1, 1})).item<double>();
    std::cout << "[ owcpg    ] seed " << seed << ": cvar:0.1 action " << averse << ", mean action " << neutral << "\n";
    EXPECT_LE(averse, 0.0);
    EXPECT_GT(neutral, 0.0);
  }
}

}  // namespace
}  // namespace rsd::agents::offline

namespace rsd::agents::offline {
namespace {

// The CODAC repository's network conventions, as options of the shared Q network: with
// action_scale/offset the network reads offset + scale·a (environment units), which must equal the
// same weights fed the converted actions; Xavier init gives zero biases and weights inside
// ±√(6 / (fan_in + fan_out)).
TEST(Baselines, QNetworkReadsEnvironmentUnitsAndXavierInit) {
  QNetworkOptions o{3, 2, 16, 2, "relu"};
  o.xavier_init = true;
  torch::manual_seed(1);
  QNetwork plain(o);
  o.action_scale = 0.1;
  o.action_offset = 0.05;
  QNetwork env_units(o);
  HardCopy(*env_units, *plain);
  const at::Tensor s = torch::randn({5, 3}), a = torch::rand({5, 2}) * 2 - 1;
  EXPECT_TRUE(torch::allclose(env_units->forward(s, a), plain->forward(s, 0.05 + 0.1 * a)));
  for (const auto& p : plain->named_parameters()) {
    SCOPED_TRACE(p.key());
    if (p.value().dim() == 1) {
      EXPECT_EQ(p.value().abs().max().item<double>(), 0.0);
    } else {
      const double bound = std::sqrt(6.0 / static_cast<double>(p.value().size(0) + p.value().size(1)));
      EXPECT_LE(p.value().abs().max().item<double>(), bound);
      EXPECT_GT(p.value().abs().max().item<double>(), 0.5 * bound);
    }
  }
  core::Config bad;
  bad.Override({"cql.xavier_init=true", "cql.orthogonal_init=true"});
  RSD_EXPECT_ERROR(baselines::MakeBaseline("cql", AgentSpec{1, 1, -1.0, 1.0}, bad, 0), "exclude each other");
  core::Config units;
  units.Override("cql.critic_action_units=raw");
  RSD_EXPECT_ERROR(baselines::MakeBaseline("cql", AgentSpec{1, 1, -1.0, 1.0}, units, 0), "unit or env");
}

}  // namespace
}  // namespace rsd::agents::offline
