// One model, three behaviours: the paper's central claim on the controlled branch task.
#include <torch/torch.h>

#include "branch_task.h"
#include "rsd/agents/rs_diffuser/rs_diffuser.h"
#include "rsd/agents/rs_diffuser/trainer.h"
#include "rsd/data/window_sampler.h"
#include "rsd/risk/risk_measure.h"
#include "test_util.h"

namespace rsd::agents {
namespace {

constexpr int kPlans = 200;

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
    return (final_x > 0).to(torch::kFloat64).mean().item<double>();
  }

  static constexpr int64_t kTrainSteps = 1500;
  static constexpr double kScale = 10.0;
  static testing::TempDir* dir_;
  static data::OfflineDataset* dataset_;
  static RsDiffuser* model_;
};

testing::TempDir* ThreeBehaviours::dir_ = nullptr;
data::OfflineDataset* ThreeBehaviours::dataset_ = nullptr;
RsDiffuser* ThreeBehaviours::model_ = nullptr;

// Without guidance the planner reproduces the data's 50/50 split: with 200 plans the count of safe
// plans has SD √(200·¼) ≈ 7.1, so 100 ± 28 (4 SD) bounds it, i.e. a fraction in [0.36, 0.64].
TEST_F(ThreeBehaviours, UnguidedMatchesDataFrequencies) {
  EXPECT_NEAR(SafeFraction("none", 0.0), 0.5, 0.14);
}

TEST_F(ThreeBehaviours, CvarGuidanceTakesTheSafeBranch) {
  EXPECT_GE(SafeFraction("cvar:0.1", kScale), 0.9);
}

TEST_F(ThreeBehaviours, UpperTailGuidanceTakesTheRiskyBranch) {
  EXPECT_LE(SafeFraction("upper:0.1", kScale), 0.1);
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
