#include "rsd/dynamics/inverse_dynamics.h"

#include <torch/torch.h>

#include <cmath>

#include "test_util.h"

namespace rsd::dynamics {
namespace {

// Both variants must learn a = clip(2·(s'₀ − s₀), −1, 1) from (s, s') pairs; 1-D actions, 3-D
// states. After training the mean squared error on fresh pairs must be small against the
// action variance (≈ 0.3): below 0.02 for the regression, 0.05 for the 10-step DDPM, whose samples
// keep some noise by construction. Masked rows must not contribute to the loss.
class InverseDynamicsVariants : public ::testing::TestWithParam<std::string> {};

std::pair<at::Tensor, at::Tensor> Pairs(int64_t n) {
  const at::Tensor s = torch::randn({n, 3});
  at::Tensor next = s.clone();
  next.select(1, 0).add_(torch::rand({n}) - 0.5);
  return {torch::cat({s, next}, 1), (2 * (next.select(1, 0) - s.select(1, 0))).clamp(-1, 1).unsqueeze(1)};
}

TEST_P(InverseDynamicsVariants, LearnsTheInverseMap) {
  torch::manual_seed(0);
  InverseDynamicsOptions o;
  o.kind = GetParam();
  o.hidden = 64;
  std::unique_ptr<InverseDynamics> f = MakeInverseDynamics(o, 3, 1);
  torch::optim::Adam adam(f->module()->parameters(), torch::optim::AdamOptions(2e-3));
  at::Generator gen = at::detail::createCPUGenerator(1);
  const at::Tensor mask = torch::ones({256});
  for (int step = 0; step < 800; ++step) {
    auto [sn, a] = Pairs(256);
    const at::Tensor loss = f->Loss(sn.narrow(1, 0, 3), sn.narrow(1, 3, 3), a, mask, gen);
    adam.zero_grad();
    loss.backward();
    adam.step();
  }
  auto [sn, a] = Pairs(1000);
  torch::NoGradGuard no_grad;
  const at::Tensor predicted = f->Predict(sn.narrow(1, 0, 3), sn.narrow(1, 3, 3), gen);
  const double mse = (predicted - a).pow(2).mean().item<double>();
  EXPECT_LT(mse, GetParam() == "mlp" ? 0.02 : 0.05) << GetParam();
  EXPECT_LE(predicted.abs().max().item<float>(), 1.0F);
  // A batch whose every row is masked out has zero loss.
  EXPECT_FLOAT_EQ(f->Loss(sn.narrow(1, 0, 3), sn.narrow(1, 3, 3), a, torch::zeros({1000}), gen).item<float>(), 0.0F);
}

INSTANTIATE_TEST_SUITE_P(Kinds, InverseDynamicsVariants, ::testing::Values("mlp", "diffusion"));

// Sampling starts from N(0, I), so training's last step must be (nearly) pure noise: ᾱ_K =
// exp(−0.1 − ½·9.9) = exp(−5.05) for every K, and ᾱ falls at every step. The old linear schedule
// ended at ᾱ_10 ≈ 0.6 and fails the first check (issue #17).
TEST(InverseDynamics, DiffusionScheduleEndsAtTheNoiseSamplingStartsFrom) {
  for (const int k : {1, 5, 10, 20}) {
    SCOPED_TRACE(k);
    const std::vector<double> ab = InverseDynamicsAlphaBars(k);
    ASSERT_EQ(ab.size(), static_cast<size_t>(k + 1));
    EXPECT_EQ(ab.front(), 1.0);
    EXPECT_LT(ab.back(), 0.01);
    EXPECT_NEAR(ab.back(), std::exp(-5.05), 1e-12);
    for (int i = 1; i <= k; ++i) EXPECT_LT(ab[i], ab[i - 1]);
  }
  RSD_EXPECT_ERROR(InverseDynamicsAlphaBars(0), "at least 1 step");
}

TEST(InverseDynamics, UnknownKindIsAnError) {
  InverseDynamicsOptions o;
  o.kind = "lookup";
  RSD_EXPECT_ERROR(MakeInverseDynamics(o, 3, 1), "use mlp or diffusion");
}

}  // namespace
}  // namespace rsd::dynamics
