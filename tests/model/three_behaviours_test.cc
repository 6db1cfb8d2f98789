// One model, three behaviours: the paper's central claim on the controlled branch task.
#include <torch/torch.h>

#include <iostream>

#include "branch_task.h"
#include "rsd/agents/rs_diffuser/rs_diffuser.h"
#include "rsd/agents/rs_diffuser/trainer.h"
#include "rsd/data/window_sampler.h"
#include "rsd/risk/risk_measure.h"
#include "test_util.h"

namespace rsd::agents {
namespace {

// 400 plans: a safe fraction near 0.93 then has a binomial SD of 0.013.
constexpr int kPlans = 400;

class ThreeBehaviours : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    dataset_ = new data::OfflineDataset(testing::BranchDataset(7, 400));
    TrainRsDiffuser(*dataset_, testing::SmallOptions(kTrainSteps), dir_->path() / "run", false);
    model_ = new RsDiffuser(RsDiffuser::LoadWeights(LatestCheckpoint(dir_->path() / "run")));
  }
  static void TearDownTestSuite() {
    delete model_;
    delete dataset_;
    delete dir_;
  }

  // Fraction of plans from the start state that take the safe (right, x > 0) branch.
  static double SafeFraction(const std::string& risk, double scale) {
    PlanOptions p;
    p.risk = risk;
    p.sampler.guide_scale = scale;
    model_->SetPlanOptions(p);
    model_->SetInferenceSeed(11);
    const PlanResult r = model_->Plan(torch::zeros({kPlans, 2}));
    const at::Tensor final_x = r.plans.select(1, testing::kBranchLength).select(1, 0);
    const double safe = (final_x > 0).to(torch::kFloat64).mean().item<double>();
    // Printed so that a run on a new CPU shows how far each result sits from its bound.
    std::cout << "[   NOTE   ] " << risk << " at w = " << scale << ": safe fraction " << safe << "\n";
    return safe;
  }

  // Why 3,000 steps and w = 20 (issue #17): at 1,500 steps and w = 10 the result depended on the
  // training run. Measured on an AVX-512 Xeon, training seeds 0–3 (the test uses seed 0):
  //   1,500 steps, w = 10: cvar:0.1 safe fraction 0.925 / 0.725 / 0.98 / 0.965, upper:0.1 0.11 / 0.12 /
  //   0 / 0.01 — seed 0's 0.11 failed the old bound of 0.1 here and passed with OPENBLAS_CORETYPE=Haswell,
  //   and seed 1's critic was too young to steer 27 % of its plans off the risky branch at any w up to 40.
  //   3,000 steps, w = 20: cvar:0.1 0.93 / 0.945 (seeds 1, 3), upper:0.1 0.055 / 0.
  // w matters for the upper tail (its signal is a third of the lower tail's: the risky branch's
  // upside +0.4 sits 0.31 above the safe branch's upper tail, its downside 0.91 below the lower
  // one), not for CVaR, which saturates with w once the critic has learnt the tails. (Widening the
  // upside to +1.0 made CVaR worse: the return range grew, so every unit-scale gap shrank.)
  static constexpr int64_t kTrainSteps = 3000;
  static constexpr double kScale = 20.0;
  static testing::TempDir* dir_;
  static data::OfflineDataset* dataset_;
  static RsDiffuser* model_;
};

testing::TempDir* ThreeBehaviours::dir_ = nullptr;
data::OfflineDataset* ThreeBehaviours::dataset_ = nullptr;
RsDiffuser* ThreeBehaviours::model_ = nullptr;

// Without guidance the planner reproduces the data's 50/50 split: with 400 plans the count of safe
// plans has SD √(400·¼) = 10, so 200 ± 40 (4 SD) bounds it, i.e. a fraction in [0.4, 0.6].
TEST_F(ThreeBehaviours, UnguidedMatchesDataFrequencies) {
  EXPECT_NEAR(SafeFraction("none", 0.0), 0.5, 0.1);
}

// Bounds 0.85 and 0.15: the worst trained model measured (0.93, 0.055; see kTrainSteps) minus
// 6 binomial SDs of 400 plans (0.013), i.e. the margin covers both the plans' sampling noise and the
// spread between training runs that rounding differences on another CPU stand in for. Far from the
// unguided 0.5 ± 0.1, so a flipped sign, a mean-only critic or a broken tail still fails.
TEST_F(ThreeBehaviours, CvarGuidanceTakesTheSafeBranch) {
  EXPECT_GE(SafeFraction("cvar:0.1", kScale), 0.85);
}

TEST_F(ThreeBehaviours, UpperTailGuidanceTakesTheRiskyBranch) {
  EXPECT_LE(SafeFraction("upper:0.1", kScale), 0.15);
}

// The critic's quantiles on each branch's clean start windows, averaged over the 200 episodes of
// that branch, against the true values: safe mean 0, CVaR_0.1 −0.05·φ(z_0.9)/0.1 ≈ −0.088;
// risky mean 0.12, CVaR_0.1 −1.0. Tolerance 0.15 (10 % of the return range 1.5): the empirical
// branch statistics themselves deviate from the true ones by < 0.04 (risky mean SE = 0.56/√200).
TEST_F(ThreeBehaviours, CriticKnowsEachBranchsTail) {
  const data::Normalizer& n = model_->shape().normalizer;
  data::WindowSampler sampler(*dataset_, testing::kBranchLength,
                              std::vector<double>(dataset_->size(), 0.0), n, 0);
  for (int branch = 0; branch < 2; ++branch) {
    std::vector<int64_t> rows;
    for (int e = branch; e < 400; e += 2) rows.push_back(static_cast<int64_t>(e) * testing::kBranchLength);
    const at::Tensor unit = model_->CriticQuantiles(sampler.Gather(rows).plan).mean(0, true);
    const at::Tensor raw = model_->shape().return_scale.FromUnit(unit);
    const double mean = risk::ParseRisk("mean").Apply(raw).item<double>();
    const double cvar = risk::ParseRisk("cvar:0.1").Apply(raw).item<double>();
    if (branch == 0) {
      EXPECT_NEAR(mean, 0.0, 0.15);
      EXPECT_NEAR(cvar, -0.088, 0.15);
    } else {
      EXPECT_NEAR(mean, 0.12, 0.15);
      EXPECT_NEAR(cvar, -1.0, 0.15);
    }
  }
}

}  // namespace
}  // namespace rsd::agents
