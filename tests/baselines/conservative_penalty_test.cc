// The units of CQL's and CODAC's densities (conservative_penalty.h). Agents work on unit actions;
// the references measure log π and draw their uniform penalty actions in the environment's units.
// Where the bounds are not ±1 (risky-pointmass: ±0.1) that changes the soft backup and the
// penalty, so the conversion must be the exact change of variables.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "rsd/agents/offline/conservative_penalty.h"
#include "rsd/agents/offline/networks.h"

namespace rsd::agents::offline {
namespace {

AgentSpec PointMassSpec() { return AgentSpec{4, 2, -0.1, 0.1}; }

// Monte Carlo ∫ π(a) da over a box, with uniform samples: volume · mean density, and its
// standard error, so the test's margin comes from its own variance.
std::pair<double, double> IntegrateDensity(const at::Tensor& log_density, double volume) {
  const at::Tensor p = log_density.exp().to(torch::kFloat64) * volume;
  const double n = static_cast<double>(p.numel());
  return {p.mean().item<double>(), p.std().item<double>() / std::sqrt(n)};
}

TEST(ConservativePenalty, EnvironmentUnitLogDensityIntegratesToOneOverTheActionBox) {
  // Property: exp(log π_unit + shift) is a density over the environment's action box [−0.1, 0.1]²
  // (area 0.04). A wrong shift (sign, factor 2 in the range) misses 1 by a factor 4–10⁴.
  torch::manual_seed(3);
  TanhGaussianActor actor(TanhGaussianOptions{4, 2, 32, 2});
  const PenaltyDensity env = MakePenaltyDensity(PointMassSpec(), true, "actions");
  const int64_t n = 400000;
  const at::Tensor obs = torch::tensor({0.3F, 0.7F, 0.1F, 0.1F}).expand({n, 4});
  const at::Tensor unit = torch::rand({n, 2}) * 1.998 - 0.999;  // inside the open box atanh needs
  torch::NoGradGuard no_grad;
  const at::Tensor log_unit = actor->LogProb(obs, unit);
  const auto [env_mass, env_se] = IntegrateDensity(log_unit + env.log_density_shift, 0.04);
  const auto [unit_mass, unit_se] = IntegrateDensity(log_unit, 4.0);
  // The last 0.1 % of each side is not sampled; a fresh policy puts far less than 1 % there.
  EXPECT_NEAR(env_mass, 1.0, 5 * env_se + 0.01) << "standard error " << env_se;
  EXPECT_NEAR(unit_mass, 1.0, 5 * unit_se + 0.01) << "standard error " << unit_se;
  EXPECT_NEAR(env.log_density_shift, -2.0 * std::log(0.1), 1e-12);
}

TEST(ConservativePenalty, ReferenceUniformActionsFillMinusOneToOneInEnvironmentUnits) {
  // The references draw U(−1, 1)^A in environment units whatever the bounds (sac/cql.py:174), with
  // density 0.5^A there; "actions" fills the action bounds. Checked through DrawPenaltyActions.
  torch::manual_seed(4);
  TanhGaussianActor actor(TanhGaussianOptions{4, 2, 32, 2});
  const at::Tensor obs = torch::rand({512, 4});
  at::Generator generator = at::detail::createCPUGenerator(5);
  const AgentSpec spec = PointMassSpec();

  const PenaltyActions reference =
      DrawPenaltyActions(*actor, obs, obs, 8, MakePenaltyDensity(spec, true, "reference"), generator);
  const at::Tensor env_actions = reference.uniform * 0.1;  // a = c + h·u with c = 0, h = 0.1
  EXPECT_GE(env_actions.min().item<double>(), -1.0);
  EXPECT_LE(env_actions.max().item<double>(), 1.0);
  EXPECT_LT(env_actions.min().item<double>(), -0.99);  // 8,192 draws per side: it reaches the ends
  EXPECT_GT(env_actions.max().item<double>(), 0.99);
  EXPECT_NEAR(reference.log_uniform, 2.0 * std::log(0.5), 1e-9);

  const PenaltyActions in_bounds =
      DrawPenaltyActions(*actor, obs, obs, 8, MakePenaltyDensity(spec, true, "actions"), generator);
  EXPECT_GE(in_bounds.uniform.min().item<double>(), -1.0);
  EXPECT_LE(in_bounds.uniform.max().item<double>(), 1.0);
  EXPECT_NEAR(in_bounds.log_uniform, -std::log(0.04), 1e-9);  // uniform over a 0.2 × 0.2 box

  // The policy samples carry the same shift as the agent's entropy.
  const PenaltyActions unit =
      DrawPenaltyActions(*actor, obs, obs, 8, MakePenaltyDensity(spec, false, "actions"), generator);
  EXPECT_NEAR(unit.log_uniform, 2.0 * std::log(0.5), 1e-9);
}

TEST(ConservativePenalty, WithUnitBoundsEveryChoiceCoincides) {
  // D4RL's MuJoCo tasks have bounds ±1: the options must change nothing there.
  const AgentSpec spec{11, 3, -1.0, 1.0};
  for (const bool env_units : {true, false}) {
    for (const char* box : {"reference", "actions"}) {
      const PenaltyDensity d = MakePenaltyDensity(spec, env_units, box);
      EXPECT_DOUBLE_EQ(d.log_density_shift, 0.0);
      EXPECT_DOUBLE_EQ(d.uniform_low, -1.0);
      EXPECT_DOUBLE_EQ(d.uniform_high, 1.0);
    }
  }
  EXPECT_THROW(MakePenaltyDensity(spec, true, "everywhere"), std::exception);
}

}  // namespace
}  // namespace rsd::agents::offline
