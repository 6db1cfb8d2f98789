#include <torch/torch.h>

#include "rsd/diffusion/noise_schedule.h"
#include "rsd/diffusion/plan_noising.h"
#include "rsd/diffusion/sampler.h"
#include "test_util.h"

namespace rsd::diffusion {
namespace {

TEST(NoiseSchedule, AlphaBarStrictlyDecreasingInsideUnitInterval) {
  for (const char* kind : {"linear", "cosine"}) {
    ScheduleOptions o;
    o.kind = kind;
    const NoiseSchedule s(o);
    EXPECT_DOUBLE_EQ(s.AlphaBar(0.0), 1.0) << kind;
    double previous = 1.0;
    for (int i = 1; i <= 1000; ++i) {
      const double a = s.AlphaBar(i / 1000.0);
      EXPECT_LT(a, previous) << kind << " at t=" << i / 1000.0;
      EXPECT_GT(a, 0.0) << kind;
      previous = a;
    }
    // The tensor form agrees with the scalar form.
    const at::Tensor t = torch::tensor({0.1F, 0.5F, 0.9F});
    const at::Tensor a = s.AlphaBar(t);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i].item<float>(), s.AlphaBar(t[i].item<float>()), 1e-6);
  }
  ScheduleOptions bad;
  bad.kind = "quadratic";
  RSD_EXPECT_ERROR(NoiseSchedule{bad}, "use linear or cosine");
}

TEST(NoiseSchedule, LinearMatchesClosedForm) {
  const NoiseSchedule s(ScheduleOptions{});
  // ᾱ(1) = exp(−0.1 − ½·19.9) for β from 0.1 to 20.
  EXPECT_NEAR(s.AlphaBar(1.0), std::exp(-0.1 - 0.5 * 19.9), 1e-12);
  const auto times = s.SamplingTimes(20);
  ASSERT_EQ(times.size(), 21U);
  EXPECT_DOUBLE_EQ(times.front(), 1.0);
  EXPECT_NEAR(times[19], 1e-3, 1e-12);
  EXPECT_DOUBLE_EQ(times.back(), 0.0);
}

TEST(PlanNoising, HoldsFrameZeroAndMasksItFromTheLoss) {
  const NoiseSchedule s(ScheduleOptions{});
  at::Generator gen = at::detail::createCPUGenerator(1);
  const at::Tensor plan = torch::randn({8, 5, 3});
  const NoisedPlans n = NoisePlans(s, plan, gen);
  EXPECT_TRUE(torch::equal(n.x_t.select(1, 0), plan.select(1, 0)));
  EXPECT_TRUE((n.t >= 1e-3).all().item<bool>() && (n.t <= 1.0).all().item<bool>());
  // A prediction wrong only on frame 0 has zero loss; wrong by 1 everywhere else, loss 1.
  at::Tensor predicted = n.noise.clone();
  predicted.select(1, 0).fill_(100.0);
  EXPECT_FLOAT_EQ(MaskedEpsilonLoss(predicted, n.noise).item<float>(), 0.0F);
  EXPECT_FLOAT_EQ(MaskedEpsilonLoss(n.noise + 1.0, n.noise).item<float>(), 1.0F);
  const at::Tensor w = torch::tensor({2.0F, 0.0F, 0.0F, 0.0F, 0.0F, 0.0F, 0.0F, 0.0F});
  EXPECT_FLOAT_EQ(MaskedEpsilonLoss(n.noise + 1.0, n.noise, w).item<float>(), 0.25F);
}

// time_power p warps the uniform draw u itself, t = t_min + (1 − t_min)·u^p: from the same generator
// state p = 1 is the default call bit for bit, and p = 3 gives the cube of the same u with the same ε.
TEST(PlanNoising, TimePowerWarpsTheSameUniformDraw) {
  const NoiseSchedule s(ScheduleOptions{});
  const double t_min = s.options().t_min;
  const at::Tensor plan = torch::randn({64, 5, 3});
  at::Generator g1 = at::detail::createCPUGenerator(7), g2 = at::detail::createCPUGenerator(7),
                g3 = at::detail::createCPUGenerator(7);
  const NoisedPlans uniform = NoisePlans(s, plan, g1);
  const NoisedPlans one = NoisePlans(s, plan, g2, {}, 1.0);
  const NoisedPlans cubed = NoisePlans(s, plan, g3, {}, 3.0);
  EXPECT_TRUE(torch::equal(uniform.t, one.t) && torch::equal(uniform.x_t, one.x_t));
  EXPECT_TRUE(torch::equal(uniform.noise, cubed.noise));
  const at::Tensor u = (uniform.t - t_min) / (1.0 - t_min);
  EXPECT_TRUE(torch::allclose(cubed.t, u.pow(3) * (1.0 - t_min) + t_min, 1e-6, 1e-7));
  EXPECT_LT(cubed.t.mean().item<double>(), uniform.t.mean().item<double>());  // mass moved toward t_min
  EXPECT_TRUE(torch::equal(cubed.x_t, NoiseTo(s, plan, cubed.t, cubed.noise)));
  at::Generator g4 = at::detail::createCPUGenerator(7);
  RSD_EXPECT_ERROR(NoisePlans(s, plan, g4, {}, 0.0), "power must be positive");
}

// With the oracle ε of a single point x_0, ε(x, t) = (x − α(t)x_0)/σ(t), deterministic DDIM's x̂_0
// is x_0 at every step, so sampling must return x_0 (to float rounding) — for any step count.
TEST(Sampler, DdimWithOracleEpsilonReproducesX0) {
  for (const char* kind : {"linear", "cosine"}) {
    ScheduleOptions o;
    o.kind = kind;
    const NoiseSchedule s(o);
    const at::Tensor x0 = torch::randn({4, 6, 3});
    const Denoiser oracle = [&](const at::Tensor& x, const at::Tensor& t) {
      const at::Tensor ab = s.AlphaBar(t).view({-1, 1, 1});
      return (x - ab.sqrt() * x0) / (1 - ab).sqrt();
    };
    for (int steps : {1, 5, 20}) {
      SamplerOptions options;
      options.steps = steps;
      at::Generator gen = at::detail::createCPUGenerator(3);
      SamplerCounts counts;
      const at::Tensor out = SamplePlans(s, oracle, x0.select(1, 0), 6, options, nullptr, gen, &counts);
      EXPECT_TRUE(torch::allclose(out, x0, 1e-4, 1e-4)) << kind << " steps " << steps;
      EXPECT_EQ(counts.denoiser_calls, steps);
    }
  }
}

// A guide that pushes every coordinate, including frame 0, by a large random amount.
class NoisyGuide : public Guide {
 public:
  at::Tensor Gradient(const at::Tensor& x, const at::Tensor&) override {
    ++calls;
    return torch::randn(x.sizes()) * 10;
  }
  int calls = 0;
};

TEST(Sampler, FrameZeroEqualsStateExactlyAfterGuidedSampling) {
  const NoiseSchedule s(ScheduleOptions{});
  const Denoiser zero = [](const at::Tensor& x, const at::Tensor&) { return torch::zeros_like(x); };
  const at::Tensor state = torch::randn({5, 3});
  for (const char* kind : {"ddim", "ddpm"}) {
    SamplerOptions options;
    options.kind = kind;
    options.steps = 7;
    options.guide_scale = 2.0;
    options.eta = 0.5;
    NoisyGuide guide;
    at::Generator gen = at::detail::createCPUGenerator(4);
    const at::Tensor out = SamplePlans(s, zero, state, 9, options, &guide, gen);
    EXPECT_TRUE(torch::equal(out.select(1, 0), state)) << kind;
    EXPECT_EQ(guide.calls, 7) << kind;
  }
}

// A guide that reads x̂_0, records what it was shown and returns a fixed gradient g0 (zero on frame 0).
class CleanEstimateGuide : public Guide {
 public:
  explicit CleanEstimateGuide(at::Tensor g0) : g0_(std::move(g0)) {}
  at::Tensor Gradient(const at::Tensor& x, const at::Tensor&) override {
    seen.push_back(x.clone());
    return g0_;
  }
  bool ReadsCleanEstimate() const override { return true; }
  std::vector<at::Tensor> seen;

 private:
  at::Tensor g0_;
};

// A linear denoiser ε̂ = c·x has ∂ε̂/∂x = c·I, so x̂_0 = (1 − σc)·x/α and the guide's g0 must reach
// x_t as (1 − σc)·g0/α. One deterministic DDIM step to t = 0 then returns x̂_0 + w·σ²·(1 − σc)·g0/α²
// (ε̃ = ε̂ − w·σ·∇_{x_t}ρ). The guide is shown x̂_0 with frame 0 reset to the state.
TEST(Sampler, CleanEstimateGuideIsCarriedBackThroughTheDenoisersJacobian) {
  const NoiseSchedule s(ScheduleOptions{});
  constexpr double kC = 0.5;
  const Denoiser linear = [](const at::Tensor& x, const at::Tensor&) { return kC * x; };
  int vjp_calls = 0;
  const DenoiserVjp vjp = [&](const at::Tensor& v) {
    ++vjp_calls;
    return kC * v;
  };
  const at::Tensor state = torch::randn({3, 2});
  at::Tensor g0 = torch::randn({3, 5, 2});
  g0.select(1, 0).zero_();
  SamplerOptions options;
  options.steps = 1;
  options.guide_scale = 0.7;
  CleanEstimateGuide guide(g0);
  at::Generator gen = at::detail::createCPUGenerator(2);
  const at::Tensor out = SamplePlans(s, linear, state, 5, options, &guide, gen, nullptr, &vjp);
  ASSERT_EQ(guide.seen.size(), 1U);
  EXPECT_EQ(vjp_calls, 1);
  EXPECT_TRUE(torch::equal(guide.seen[0].select(1, 0), state));
  const double t = s.SamplingTimes(1)[0], alpha = s.Alpha(t), sigma = s.Sigma(t);
  const at::Tensor expected = guide.seen[0] + 0.7 * sigma * sigma * (1 - sigma * kC) / (alpha * alpha) * g0;
  EXPECT_TRUE(torch::allclose(out.narrow(1, 1, 4), expected.narrow(1, 1, 4), 1e-3, 1e-3));
  EXPECT_TRUE(torch::equal(out.select(1, 0), state));
  RSD_EXPECT_ERROR(SamplePlans(s, linear, state, 5, options, &guide, gen), "vector-Jacobian product");
}

// A guide that returns a fixed gradient whatever x it is shown.
class FixedGuide : public Guide {
 public:
  explicit FixedGuide(at::Tensor g) : g_(std::move(g)) {}
  at::Tensor Gradient(const at::Tensor&, const at::Tensor&) override { return g_.clone(); }

 private:
  at::Tensor g_;
};

// With ε̂ = 0 one deterministic DDIM step to t = 0 returns x/α + w·σ²·g̃/α, g̃ the step's gradient,
// so the guided plan minus the unguided one (same noise) is w·σ²/α·g̃. guide_norm = "none" keeps g
// (the paper's step, as steep as the measure); "rms" divides each plan's g by its RMS over frames
// 1…H: two plans whose gradients differ 100-fold in size then move by the same amount, each in its
// own gradient's direction, and the counts still report the raw gradients' mean RMS.
TEST(Sampler, RmsGuideNormGivesEveryPlanTheSameStepInItsGradientsDirection) {
  const NoiseSchedule s(ScheduleOptions{});
  const Denoiser zero = [](const at::Tensor& x, const at::Tensor&) { return torch::zeros_like(x); };
  const at::Tensor state = torch::randn({2, 3});
  at::Tensor g = torch::randn({2, 5, 3});
  g.select(1, 0).zero_();
  g[1].mul_(100.0);
  const auto rms = [](const at::Tensor& plan) {  // over frames 1…4
    return plan.narrow(0, 1, 4).square().mean().sqrt().item<double>();
  };
  SamplerOptions options;
  options.steps = 1;
  const double t = s.SamplingTimes(1)[0], alpha = s.Alpha(t), sigma = s.Sigma(t);
  at::Generator base_gen = at::detail::createCPUGenerator(5);
  const at::Tensor unguided = SamplePlans(s, zero, state, 5, options, nullptr, base_gen);
  options.guide_scale = 0.3;
  for (const char* norm : {"none", "rms"}) {
    options.guide_norm = norm;
    FixedGuide guide(g);
    at::Generator gen = at::detail::createCPUGenerator(5);
    SamplerCounts counts;
    const at::Tensor step = (SamplePlans(s, zero, state, 5, options, &guide, gen, &counts) - unguided) /
                            (0.3 * sigma * sigma / alpha);
    ASSERT_EQ(counts.guide_rms_by_step.size(), 1U);
    EXPECT_NEAR(counts.guide_rms_by_step[0], (rms(g[0]) + rms(g[1])) / 2, 1e-3 * rms(g[1])) << norm;
    for (int p = 0; p < 2; ++p) {
      const at::Tensor expected = std::string(norm) == "rms" ? g[p] / rms(g[p]) : g[p];
      EXPECT_TRUE(torch::allclose(step[p], expected, 1e-3, 1e-3 * rms(expected))) << norm << " plan " << p;
    }
  }
  options.guide_norm = "unit";
  FixedGuide guide(g);
  at::Generator gen = at::detail::createCPUGenerator(5);
  RSD_EXPECT_ERROR(SamplePlans(s, zero, state, 5, options, &guide, gen), "plan.guide_norm 'unit' is unknown");
}

TEST(Sampler, SameGeneratorSeedSamePlans) {
  const NoiseSchedule s(ScheduleOptions{});
  const Denoiser shrink = [](const at::Tensor& x, const at::Tensor&) { return 0.5 * x; };
  const at::Tensor state = torch::zeros({2, 2});
  SamplerOptions options;
  options.kind = "ddpm";
  at::Generator a = at::detail::createCPUGenerator(9), b = at::detail::createCPUGenerator(9);
  EXPECT_TRUE(torch::equal(SamplePlans(s, shrink, state, 4, options, nullptr, a),
                           SamplePlans(s, shrink, state, 4, options, nullptr, b)));
  options.kind = "euler";
  RSD_EXPECT_ERROR(SamplePlans(s, shrink, state, 4, options, nullptr, a), "use ddim or ddpm");
}

}  // namespace
}  // namespace rsd::diffusion
