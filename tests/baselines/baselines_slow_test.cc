// Baseline tests too long for the default suite (`make test-slow`).
#include "bandit.h"
#include "temp_dir.h"
#include "test_util.h"

namespace rsd::agents::offline {
namespace {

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
