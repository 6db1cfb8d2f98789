#include "rsd/risk/risk_measure.h"

#include <torch/torch.h>

#include "rsd/risk/return_metrics.h"
#include "test_util.h"

namespace rsd::risk {
namespace {

// Ascending random quantiles [B, N] in float64 (so finite differences are accurate).
torch::Tensor RandomQuantiles(int64_t b, int64_t n, uint64_t seed) {
  torch::manual_seed(seed);
  return std::get<0>(torch::randn({b, n}, torch::kFloat64).sort(-1));
}

TEST(RiskMeasure, ParsesAcceptedFormsAndRoundTrips) {
  for (const char* spec : {"cvar:0.1", "upper:0.1", "var:0.05", "mean", "wang:-0.75"}) {
    EXPECT_EQ(ParseRisk(spec).ToString(), spec);
  }
  EXPECT_EQ(ParseRiskList("cvar:0.05,mean,upper:0.1").size(), 3U);
}

TEST(RiskMeasure, BadSpecsListTheAcceptedForms) {
  for (const char* spec : {"cvar", "cvar:abc", "cvar:0", "cvar:1.5", "median", "var:", ""}) {
    RSD_EXPECT_ERROR(ParseRisk(spec), "accepted forms");
  }
  RSD_EXPECT_ERROR(ParseRiskList("cvar:0.1,,mean"), "empty entry");
}

TEST(RiskMeasure, CvarAtOneIsMeanAndBelowMean) {
  const torch::Tensor q = RandomQuantiles(16, 32, 1);
  const torch::Tensor mean = ParseRisk("mean").Apply(q);
  EXPECT_TRUE(torch::allclose(ParseRisk("cvar:1").Apply(q), mean));
  EXPECT_TRUE(torch::allclose(q.mean(-1), mean));
  for (double alpha : {0.01, 0.05, 0.1, 0.25, 0.5, 0.9}) {
    const torch::Tensor cvar = RiskMeasure(RiskKind::kCvar, alpha).Apply(q);
    EXPECT_TRUE((cvar <= mean + 1e-12).all().item<bool>()) << alpha;
    const torch::Tensor upper = RiskMeasure(RiskKind::kUpper, alpha).Apply(q);
    EXPECT_TRUE((upper >= mean - 1e-12).all().item<bool>()) << alpha;
  }
}

TEST(RiskMeasure, CvarIsMonotoneInAlpha) {
  const torch::Tensor q = RandomQuantiles(16, 32, 2);
  torch::Tensor previous = RiskMeasure(RiskKind::kCvar, 0.01).Apply(q);
  for (int k = 2; k <= 100; ++k) {
    const torch::Tensor current = RiskMeasure(RiskKind::kCvar, k / 100.0).Apply(q);
    EXPECT_TRUE((current >= previous - 1e-12).all().item<bool>()) << k;
    previous = current;
  }
}

TEST(RiskMeasure, MatchesPaperEquationNine) {
  // N = 10 midpoints 0.05, 0.15, …: CVaR_0.2 averages τ ≤ 0.2, i.e. the lowest two quantiles.
  const torch::Tensor q = torch::arange(10, torch::kFloat64).unsqueeze(0);
  EXPECT_DOUBLE_EQ(ParseRisk("cvar:0.2").Apply(q).item<double>(), 0.5);
  EXPECT_DOUBLE_EQ(ParseRisk("upper:0.2").Apply(q).item<double>(), 8.5);
  EXPECT_DOUBLE_EQ(ParseRisk("var:0.2").Apply(q).item<double>(), 1.0);
  // α below τ_1 keeps the single lowest quantile instead of an empty (NaN) mean.
  EXPECT_DOUBLE_EQ(ParseRisk("cvar:0.01").Apply(q).item<double>(), 0.0);
}

TEST(RiskMeasure, WangWeightsAreADistributionShiftedByEta) {
  const std::vector<double> averse = ParseRisk("wang:-0.75").Weights(32);
  const std::vector<double> neutral = ParseRisk("wang:0").Weights(32);
  double total = 0;
  for (size_t i = 0; i < averse.size(); ++i) {
    total += averse[i];
    EXPECT_NEAR(neutral[i], 1.0 / 32, 1e-9);
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  EXPECT_GT(averse.front(), averse.back());  // η < 0 weights the lower tail
}

TEST(RiskMeasure, TorchVersionEqualsMetricVersion) {
  // With N = 100 returns used as quantiles, the midpoint rule τ_i ≤ α picks exactly the lowest
  // floor(α·N) values, so both definitions coincide for α·N integral.
  torch::manual_seed(3);
  const torch::Tensor values = torch::randn({100}, torch::kFloat64) * 10;
  const torch::Tensor sorted = std::get<0>(values.sort());
  std::vector<double> returns(values.data_ptr<double>(), values.data_ptr<double>() + 100);
  for (double alpha : {0.05, 0.1, 0.2, 0.5, 1.0}) {
    EXPECT_NEAR(RiskMeasure(RiskKind::kCvar, alpha).Apply(sorted).item<double>(),
                EmpiricalCvar(returns, alpha), 1e-9)
        << alpha;
    EXPECT_NEAR(RiskMeasure(RiskKind::kVar, alpha).Apply(sorted).item<double>(),
                EmpiricalVar(returns, alpha), 1e-9)
        << alpha;
  }
  EXPECT_NEAR(ParseRisk("mean").Apply(sorted).item<double>(), Mean(returns), 1e-9);
}

TEST(RiskMeasure, GradientMatchesFiniteDifferences) {
  const torch::Tensor base = RandomQuantiles(3, 32, 4);
  for (const char* spec : {"cvar:0.1", "upper:0.1", "var:0.05", "mean", "wang:-0.75"}) {
    const RiskMeasure measure = ParseRisk(spec);
    const torch::Tensor q = base.clone().requires_grad_(true);
    measure.Apply(q).sum().backward();
    const torch::Tensor grad = q.grad();
    const double h = 1e-6;
    for (int64_t i = 0; i < 32; ++i) {
      torch::Tensor plus = base.clone(), minus = base.clone();
      plus.index_put_({0, i}, plus.index({0, i}) + h);
      minus.index_put_({0, i}, minus.index({0, i}) - h);
      const double fd =
          (measure.Apply(plus)[0].item<double>() - measure.Apply(minus)[0].item<double>()) / (2 * h);
      EXPECT_NEAR(grad.index({0, i}).item<double>(), fd, 1e-7) << spec << " i=" << i;
    }
  }
}

}  // namespace
}  // namespace rsd::risk
