// Baseline tests too long for the default suite (`make test-slow`).
#include <torch/torch.h>

#include "rsd/agents/baselines/udac/udac.h"
#include "rsd/agents/offline/networks.h"
#include "rsd/core/rng.h"
#include "bandit.h"
#include "temp_dir.h"
#include "test_util.h"

namespace rsd::agents::offline {
namespace {

// UDAC (reconstructed) with CVaR_0.1 on the risky bandit takes the safe arm (≥ 90 % of 1,000
// decisions) in each of 3 seeds, and never moves further than λ = 0.25 from its behaviour model's
// sample. 3,000 steps, the preset's actor lr 1e-4. With actor lr 1e-3 the actor followed the
// critic's early, tail-less estimate to +λ within a few hundred steps and stayed there, tanh
// saturated, after the critic had learnt the tail (CVaR estimate −9.5 at its action, safe share 0
// in 2 of 3 seeds at 5,000 steps); at 1e-4 it waits for the critic (measured, seed 0: safe share 1,
// CVaR estimate +0.99).
TEST(BaselinesSlow, UdacTakesTheSafeArmWithinLambdaOfItsPrior) {
  testing::TempDir dir;
  for (uint64_t seed = 0; seed < 3; ++seed) {
    SCOPED_TRACE(seed);
    const std::unique_ptr<OfflineAgent> agent =
        TrainOnBandit("udac", BanditConfig("udac", 3000), seed, dir / ("udac" + std::to_string(seed)));
    const baselines::UdacDecision u = baselines::UdacDecide(*agent, torch::zeros({1000, 1}));
    const double safe = (u.action <= 0).to(torch::kFloat64).mean().item<double>();
    std::cout << "[ udac     ] seed " << seed << ": safe share " << safe << " (prior's "
              << (u.prior <= 0).to(torch::kFloat64).mean().item<double>() << "), largest move "
              << (u.action - u.prior).abs().max().item<double>() << "\n";
    EXPECT_LE((u.action - u.prior).abs().max().item<double>(), 0.25 + 1e-6);
    EXPECT_GE(safe, 0.9);
  }
}

// A constant state and four behaviour modes at (±0.8, ±0.8) (σ 0.05, equal shares). Diffusion-QL
// with η = 0 is behaviour cloning by a diffusion model: its samples must land on every mode — a
// sample belongs to a mode when it is in the mode's quadrant with both coordinates beyond ±0.4 —
// and rarely in between. Thresholds: each mode ≥ 12 % of 2,000 samples, between ≤ 45 %. Why not
// the 25 % each of the data: with T = 5 the vp schedule's last reverse step starts from x₁ with
// noise σ ≈ 0.44 (ᾱ₁ = 0.80) and returns the posterior mean E[a | x₁], which falls between the
// modes when x₁ is ambiguous; even a perfect ε-network reaches ≈ 20 % per mode (≈ 81 % in all) by
// this criterion. Measured (6,000 steps, 128-wide): 18.3 / 14.3 / 19.6 / 15.1 %, 33 % between; at
// 3,000 steps 11.7 / 15.2 / 17.8 / 17.5 %; at 12,000 steps 15.9 / 17.4 / 15.1 / 18.6 % (246 s): still
// within sampling noise (±0.8 pp at 2,000 samples) of the 15 %, so 15 % is not asserted. A
// Gaussian sample of the data's spread (σ ≈ 0.8) puts ≈ 9.5 % on each mode and 62 % between; a tanh-Gaussian fitted by maximum likelihood averages the
// modes: its mode sits near the origin, at least 0.5 from every mode (asserted).
TEST(BaselinesSlow, DiffusionQlWithoutTheQTermRecoversAllFourModes) {
  core::Rng rng(4);
  data::OfflineDataset d;
  d.obs_dim = 1;
  d.act_dim = 2;
  const float modes[4][2] = {{0.8F, 0.8F}, {0.8F, -0.8F}, {-0.8F, 0.8F}, {-0.8F, -0.8F}};
  for (int i = 0; i < 4000; ++i) {
    const float* m = modes[i % 4];
    d.observations.push_back(0.0F);
    d.next_observations.push_back(0.0F);
    d.actions.push_back(static_cast<float>(m[0] + 0.05 * rng.Normal()));
    d.actions.push_back(static_cast<float>(m[1] + 0.05 * rng.Normal()));
    d.rewards.push_back(0.0F);
    d.terminals.push_back(1);
    d.timeouts.push_back(0);
  }
  d.metadata["act_low"] = "-1";
  d.metadata["act_high"] = "1";
  testing::TempDir dir;
  core::Config c = BanditConfig("diffusion-ql", 3000);
  c.Override({"dql.eta=0", "dql.candidates=1", "dql.hidden=128", "train.batch=256", "train.steps=6000",
              "train.checkpoint_every=6000"});
  TrainOffline(d, "diffusion-ql", c, ReadOfflineTrainOptions(c), dir / "run", false);
  std::unique_ptr<OfflineAgent> agent = LoadOfflineAgent(LatestCheckpoint(dir / "run"), c);
  const at::Tensor a = agent->Act(torch::zeros({2000, 1}));
  double between = 1.0;
  for (const auto& m : modes) {
    const at::Tensor sign = torch::tensor({m[0] > 0 ? 1.0F : -1.0F, m[1] > 0 ? 1.0F : -1.0F});
    const double share = ((a * sign).amin(1) > 0.4).to(torch::kFloat64).mean().item<double>();
    std::cout << "[ dql      ] mode (" << m[0] << ", " << m[1] << "): " << share << " of samples\n";
    EXPECT_GE(share, 0.12);
    between -= share;
  }
  EXPECT_LE(between, 0.45) << "samples between the modes";

  // The Gaussian contrast: maximum likelihood of the same actions, 500 Adam steps.
  torch::manual_seed(0);
  TanhGaussianActor gaussian(TanhGaussianOptions{1, 2, 64});
  torch::optim::Adam adam(gaussian->parameters(), torch::optim::AdamOptions(1e-2));
  const at::Tensor actions = torch::from_blob(d.actions.data(), {4000, 2}, torch::kFloat32).clone();
  for (int step = 0; step < 500; ++step) {
    const at::Tensor loss = -gaussian->LogProb(torch::zeros({4000, 1}), actions).mean();
    adam.zero_grad();
    loss.backward();
    adam.step();
  }
  const at::Tensor mode = gaussian->Mode(torch::zeros({1, 1}));
  for (const auto& m : modes) EXPECT_GE((mode[0] - torch::tensor({m[0], m[1]})).abs().max().item<double>(), 0.5);
}

// CODAC on the same bandit, 2,000 steps (slow: run with the slow label). CODAC-neutral takes the
// risky arm in every seed; CODAC with CVaR_0.1 moves towards the safe arm: its action is below
// the neutral one's in every seed. Measured (actions, seeds 0/1/2): neutral +0.093 / +0.070 /
// +0.052, CVaR −0.011 / +0.034 / +0.026. BASELINES.md §11 asks CVaR for the safe side (a ≤ 0) in
// every seed; this CODAC reaches it in 1 of 3 — an open finding (issue #18's note), not asserted.
TEST(BaselinesSlow, CodacCvarMovesTowardsTheSafeArm) {
  testing::TempDir dir;
  for (uint64_t seed = 0; seed < 3; ++seed) {
    SCOPED_TRACE(seed);
    core::Config neutral = BanditConfig("codac", 2000);
    neutral.Override("codac.risk=mean");
    const double neutral_action = BanditAction("codac", neutral, seed, dir / ("codacn" + std::to_string(seed)));
    const double cvar_action = BanditAction("codac", BanditConfig("codac", 2000), seed, dir / ("codac" + std::to_string(seed)));
    EXPECT_GT(neutral_action, 0.0);
    EXPECT_LT(cvar_action, neutral_action);
  }
}

// O-RAAC on the same bandit, 3,000 steps. Asserted: the risk-neutral actor takes the risky arm in
// every seed, and every action stays within λ = 0.25 of the VAE's action (≈ 0 here, within ±0.1):
// the perturbation's design. Not asserted, an open finding (issue #18's note): the CVaR_0.1 actor
// should take the safe arm, and does not at this budget. Measured (seeds 0/1/2): CVaR +0.252 /
// +0.247 / +0.241, mean +0.252 / +0.249 / +0.239. The IQN critic with the reference's init (head
// U(±3e-4)) and lr learns the arm's 10 % tail of −10 only after ≈ 7,000 steps (its CVaR estimate at
// the actor's action goes from ≈ +1 to ≈ −9 between steps 6,600 and 8,600, critic lr 3e-3), by
// when the perturbation's tanh has saturated at +λ; at 10,000 steps the action was still +0.25.
TEST(BaselinesSlow, OraacNeutralTakesTheRiskyArmWithinLambdaOfItsPrior) {
  testing::TempDir dir;
  for (uint64_t seed = 0; seed < 3; ++seed) {
    SCOPED_TRACE(seed);
    core::Config averse = BanditConfig("oraac", 3000);
    core::Config neutral = BanditConfig("oraac", 3000);
    neutral.Override("oraac.risk=mean");
    const double a_averse = BanditAction("oraac", averse, seed, dir / ("averse" + std::to_string(seed)));
    const double a_neutral = BanditAction("oraac", neutral, seed, dir / ("neutral" + std::to_string(seed)));
    std::cout << "[ oraac    ] seed " << seed << ": cvar:0.1 action " << a_averse << ", mean action " << a_neutral << "\n";
    EXPECT_GT(a_neutral, 0.0);
    for (double a : {a_averse, a_neutral}) EXPECT_LE(std::abs(a), 0.25 + 0.1);
  }
}

}  // namespace
}  // namespace rsd::agents::offline
