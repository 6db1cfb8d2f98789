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

}  // namespace
}  // namespace rsd::agents::offline
