#include <torch/torch.h>

#include "rsd/critic/quantile_critic.h"
#include "rsd/critic/risk_guide.h"
#include "rsd/risk/risk_measure.h"
#include "test_util.h"

namespace rsd::critic {
namespace {

QuantileCriticOptions SmallCritic(int64_t in_dim, int64_t frames, int64_t quantiles) {
  QuantileCriticOptions o;
  o.trunk.in_dim = in_dim;
  o.trunk.frames = frames;
  o.trunk.d_model = 32;
  o.trunk.depth = 1;
  o.trunk.heads = 4;
  o.quantiles = quantiles;
  return o;
}

TEST(QuantileHuberLoss, HandComputedCase) {
  // N = 2 (τ = 0.25, 0.75), κ = 1, target 1, predictions 0 and 3:
  // u = (1, −2): |0.25 − 0|·½·1² = 0.125 and |0.75 − 1|·(2 − ½) = 0.375 → mean 0.25.
  const at::Tensor predicted = torch::tensor({{0.0F, 3.0F}});
  const at::Tensor target = torch::tensor({1.0F});
  EXPECT_FLOAT_EQ(QuantileHuberLoss(predicted, target, 1.0).item<float>(), 0.25F);
  // κ = 2: u = 1 is quadratic ½·1/2 = 0.25 → 0.0625; u = −2 is quadratic ½·4/2 = 1 → 0.25; mean 0.15625.
  EXPECT_FLOAT_EQ(QuantileHuberLoss(predicted, target, 2.0).item<float>(), 0.15625F);
  RSD_EXPECT_ERROR(QuantileHuberLoss(predicted, target, 0.0), "kappa");
}

TEST(QuantileCritic, MonotoneHeadNeverCrosses) {
  torch::manual_seed(0);
  QuantileCritic critic(SmallCritic(3, 5, 16));
  const at::Tensor z = critic->forward(torch::randn({64, 5, 3}) * 5, torch::rand({64}));
  EXPECT_TRUE((z.diff(1, 1) >= 0).all().item<bool>());
}

// On a fixed plan with returns R ~ U(−1, 1), the τ-quantile is 2τ − 1. Quantile regression with
// 32 midpoints should land each within 0.1 after training. κ must be small against the spread of
// the returns: with κ = 1 on a range of 2 the Huber loss is quadratic almost everywhere and its
// minimiser is the τ-expectile, not the τ-quantile (for U(−1, 1) the 0.016-expectile is ≈ −0.78). The last steps' targets are what the
// fit tracks: with Adam at lr 1e-3 the estimate averages roughly the last ~1000 batches' worth of
// targets, whose τ-quantile has SE ≈ √(τ(1−τ)/n)/f < 0.01, so 0.1 bounds the optimisation error.
TEST(QuantileCritic, ConvergesToKnownQuantiles) {
  torch::manual_seed(1);
  torch::set_num_threads(1);
  QuantileCritic critic(SmallCritic(2, 3, 32));
  torch::optim::Adam opt(critic->parameters(), torch::optim::AdamOptions(1e-2));
  const at::Tensor x = torch::zeros({128, 3, 2});
  const at::Tensor t = torch::full({128}, 0.5F);
  for (int step = 0; step < 400; ++step) {
    if (step == 300) opt.param_groups()[0].options().set_lr(1e-3);  // settle: shrink the jitter
    const at::Tensor target = torch::rand({128}) * 2 - 1;
    const at::Tensor loss = QuantileHuberLoss(critic->forward(x, t), target, 0.01);
    opt.zero_grad();
    loss.backward();
    opt.step();
  }
  torch::NoGradGuard no_grad;
  const at::Tensor z = critic->forward(x.narrow(0, 0, 1), t.narrow(0, 0, 1))[0];
  const std::vector<double> tau = risk::QuantileMidpoints(32);
  for (int i = 0; i < 32; ++i) EXPECT_NEAR(z[i].item<float>(), 2 * tau[i] - 1, 0.1) << "quantile " << i;
}

TEST(RiskGuide, GradientMatchesFiniteDifferencesAndSkipsFrameZero) {
  torch::manual_seed(2);
  QuantileCritic critic(SmallCritic(2, 4, 8));
  critic->to(torch::kFloat64);
  RiskGuide guide(critic, risk::ParseRisk("cvar:0.25"));
  const at::Tensor x = torch::randn({2, 4, 2}, torch::kFloat64);
  const at::Tensor t = torch::full({2}, 0.3, torch::kFloat64);
  const at::Tensor g = guide.Gradient(x, t);
  EXPECT_TRUE(torch::equal(g.select(1, 0), torch::zeros({2, 2}, torch::kFloat64)));
  const double h = 1e-6;
  for (int64_t f = 1; f < 4; ++f) {
    for (int64_t d = 0; d < 2; ++d) {
      at::Tensor plus = x.clone(), minus = x.clone();
      plus[0][f][d] += h;
      minus[0][f][d] -= h;
      const double fd = (guide.Objective(plus, t)[0].item<double>() -
                         guide.Objective(minus, t)[0].item<double>()) / (2 * h);
      EXPECT_NEAR(g[0][f][d].item<double>(), fd, 1e-6 + 1e-4 * std::abs(fd)) << f << "," << d;
    }
  }
  // Critic parameters receive no gradient from guidance.
  for (const auto& p : critic->parameters()) EXPECT_FALSE(p.grad().defined());
}

}  // namespace
}  // namespace rsd::critic
