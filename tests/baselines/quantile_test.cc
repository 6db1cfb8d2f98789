// The quantile toolkit of the distributional baselines (agents/offline/quantile.h).
#include "rsd/agents/offline/quantile.h"

#include <torch/torch.h>

#include "test_util.h"

namespace rsd::agents::offline {
namespace {

// The loss written as the definition reads, one (b, i, j) at a time, in double precision.
double LoopLoss(const at::Tensor& z, const at::Tensor& tau, const at::Tensor& y, const at::Tensor& w, double kappa,
                bool sum_over_i) {
  const int64_t b = z.size(0), n = z.size(1), m = y.size(1);
  double total = 0;
  for (int64_t s = 0; s < b; ++s) {
    double over_i = 0;
    for (int64_t i = 0; i < n; ++i) {
      double over_j = 0;
      for (int64_t j = 0; j < m; ++j) {
        const double u = y[s][j].item<double>() - z[s][i].item<double>();
        const double huber = std::abs(u) <= kappa ? 0.5 * u * u / kappa : std::abs(u) - 0.5 * kappa;
        const double rho = std::abs(tau[s][i].item<double>() - (u < 0 ? 1.0 : 0.0)) * huber;
        over_j += (w.defined() ? w[s][j].item<double>() : 1.0 / static_cast<double>(m)) * rho;
      }
      over_i += over_j;
    }
    total += sum_over_i ? over_i : over_i / static_cast<double>(n);
  }
  return total / static_cast<double>(b);
}

// B = 3, N = 5, M = 7, all different, so pairing τ with the target axis (RAMAC's mix-up,
// BASELINES.md §7.6) or reducing over the wrong axis cannot give the loop's value.
TEST(QuantileHuber, MatchesTheLoopWithUnequalShapes) {
  torch::manual_seed(3);
  const at::Tensor z = torch::randn({3, 5}) * 2, y = torch::randn({3, 7}) * 2;
  at::Generator gen = at::detail::createCPUGenerator(4);
  const Fractions f = IqnFractions(3, 5, gen), g = IqnFractions(3, 7, gen);
  for (const double kappa : {1.0, 0.5}) {
    EXPECT_NEAR(QuantileHuberLoss(z, f.tau, y, g.weight, kappa).item<double>(), LoopLoss(z, f.tau, y, g.weight, kappa, false), 1e-5);
    EXPECT_NEAR(QuantileHuberLoss(z, f.tau, y, at::Tensor(), kappa).item<double>(), LoopLoss(z, f.tau, y, {}, kappa, false), 1e-5);
    EXPECT_NEAR(QuantileHuberLoss(z, f.tau, y, g.weight, kappa, QuantileReduction::kSumOverPredicted).item<double>(),
                LoopLoss(z, f.tau, y, g.weight, kappa, true), 1e-5);
  }
  // The two reductions differ by exactly N.
  EXPECT_NEAR(QuantileHuberLoss(z, f.tau, y, {}, 1.0, QuantileReduction::kSumOverPredicted).item<double>(),
              5.0 * QuantileHuberLoss(z, f.tau, y, {}, 1.0).item<double>(), 1e-5);
  // A shared [N] τ broadcasts over the batch.
  const at::Tensor shared = f.tau[0];
  EXPECT_NEAR(QuantileHuberLoss(z, shared, y, {}, 1.0).item<double>(),
              LoopLoss(z, shared.unsqueeze(0).expand({3, 5}), y, {}, 1.0, false), 1e-5);
  RSD_EXPECT_ERROR(QuantileHuberLoss(z, g.tau, y, {}, 1.0), "fractions");
  RSD_EXPECT_ERROR(QuantileHuberLoss(z, f.tau, y, f.weight, 1.0), "target weights");
}

// Free quantiles fitted by SGD to samples of {−10 w.p. 0.1, +3 w.p. 0.9} settle at the law's
// quantiles: −10 below τ = 0.1 and +3 above. Fractions at midpoints (2i−1)/20, N = 10: the first
// (0.05) is the only one below 0.1. κ = 0.05: the Huber smoothing shifts the fixed point of the
// τ = 0.15 quantile by 0.1·0.85·κ / (0.9·0.15) = 0.03 below 3 (at κ = 1 by 0.63 — Huber
// quantiles are not exact quantiles), the others by less. 4,000 Adam steps of 256 samples;
// tolerance 0.5, far above that bias and Adam's jitter around the fixed point (lr 0.05).
TEST(QuantileHuber, RegressionRecoversTheQuantilesOfARiskyLaw) {
  torch::manual_seed(0);
  at::Tensor z = torch::zeros({1, 10}, torch::requires_grad());
  torch::optim::Adam adam({z}, torch::optim::AdamOptions(0.05));
  const Fractions f = MidpointFractions(1, 10);
  for (int step = 0; step < 4000; ++step) {
    const at::Tensor y = torch::where(torch::rand({1, 256}) < 0.1, torch::full({1, 256}, -10.0), torch::full({1, 256}, 3.0));
    const at::Tensor loss = QuantileHuberLoss(z, f.tau, y, {}, 0.05);
    adam.zero_grad();
    loss.backward();
    adam.step();
  }
  EXPECT_NEAR(z[0][0].item<double>(), -10.0, 0.5);
  for (int i = 1; i < 10; ++i) EXPECT_NEAR(z[0][i].item<double>(), 3.0, 0.5) << i;
}

// CODAC's fractions: masses positive and summing to 1 per row, midpoints ascending in (0, 1),
// the first at half the first mass. Midpoint fractions are (2i−1)/2N with mass 1/N.
TEST(QuantileFractions, IqnAndMidpointFractionsAreValid) {
  at::Generator gen = at::detail::createCPUGenerator(1);
  const Fractions f = IqnFractions(4, 32, gen);
  EXPECT_TRUE(torch::allclose(f.weight.sum(1), torch::ones({4}), 1e-5, 1e-6));
  EXPECT_GT(f.weight.min().item<double>(), 0.0);
  EXPECT_TRUE((f.tau.slice(1, 1) > f.tau.slice(1, 0, 31)).all().item<bool>());
  EXPECT_TRUE(torch::allclose(f.tau.select(1, 0), 0.5 * f.weight.select(1, 0)));
  EXPECT_LT(f.tau.max().item<double>(), 1.0);
  const Fractions m = MidpointFractions(2, 4);
  EXPECT_TRUE(torch::allclose(m.tau[1], torch::tensor({0.125F, 0.375F, 0.625F, 0.875F})));
  EXPECT_TRUE(torch::allclose(m.weight, torch::full({2, 4}, 0.25)));
}

// CVaR_α weights 1{τ < α}/α clamped (CODAC: 5, so ½·CVaR_0.1); neutral weights 1.
TEST(QuantileFractions, DistortionWeights) {
  const at::Tensor tau = torch::tensor({0.05F, 0.099F, 0.1F, 0.5F});
  EXPECT_TRUE(torch::allclose(DistortionWeights(tau, "cvar", 0.1, 5.0), torch::tensor({5.0F, 5.0F, 0.0F, 0.0F})));
  EXPECT_TRUE(torch::allclose(DistortionWeights(tau, "cvar", 0.1, 100.0), torch::tensor({10.0F, 10.0F, 0.0F, 0.0F})));
  EXPECT_TRUE(torch::allclose(DistortionWeights(tau, "neutral", 0.1, 5.0), torch::ones({4})));
  RSD_EXPECT_ERROR(DistortionWeights(tau, "wang", 0.1, 5.0), "unknown");
}

}  // namespace
}  // namespace rsd::agents::offline
