// The fused inference path (nn/fused_dit.h, critic/fused_critic.h) against the LibTorch modules it
// replaces at inference: same outputs and same input gradients within float32 rounding.
//
// Tolerances: both paths compute in float32 with the same operations in different orders (sgemm
// blocking, LayerNorm accumulation), so each result differs by a few units of float rounding
// (1.2e-7) times the depth of the computation; 2e-5 of the result's own scale leaves a factor
// ~10 of headroom while any real mistake (a missed modulation, a transposed product, a wrong
// softmax derivative) shows up as an error of order 1.
#include <ATen/Parallel.h>
#include <torch/torch.h>

#include <iostream>

#include "rsd/agents/rs_diffuser/rs_diffuser.h"
#include "rsd/critic/fused_critic.h"
#include "rsd/critic/quantile_critic.h"
#include "rsd/critic/risk_guide.h"
#include "rsd/nn/amx_bf16.h"
#include "rsd/nn/dit.h"
#include "rsd/nn/fast_linear.h"
#include "rsd/nn/fused_dit.h"
#include "rsd/nn/mlp.h"
#include "rsd/nn/packed_linear.h"
#include "rsd/risk/risk_measure.h"
#include "test_util.h"

namespace rsd::nn {
namespace {

constexpr double kRelativeTolerance = 2e-5;

// Each test runs once per packed-product kernel this CPU has (nn/packed_linear.h), so the AVX2
// kernel is checked on an AVX-512 machine too; the kernel in use is restored afterwards.
class PerKernel {
 public:
  PerKernel() : saved_(ActivePackedKernel()) {}
  ~PerKernel() { SetPackedKernel(saved_); }
  template <typename Body>
  void Run(const Body& body) {
    for (const PackedKernel kernel : {PackedKernel::kAvx512, PackedKernel::kAvx2, PackedKernel::kBlas}) {
      if (!PackedKernelSupported(kernel)) {
        // Said, not silent: the kernels this CPU has are still checked.
        std::cout << "[   NOTE   ] the " << PackedKernelName(kernel) << " kernel is not checked: this CPU cannot run it\n";
        continue;
      }
      SetPackedKernel(kernel);
      SCOPED_TRACE(PackedKernelName(kernel));
      body();
    }
  }

 private:
  PackedKernel saved_;
};

// Every parameter redrawn at a scale where each layer matters: the zero-initialised adaLN gates
// and output layers would otherwise hide most of the network.
void RandomizeWeights(torch::nn::Module& module, double scale) {
  torch::NoGradGuard no_grad;
  for (at::Tensor& p : module.parameters()) p.copy_(torch::randn_like(p) * scale);
}

// max |a − b| relative to max |b|, the reference's own scale.
double RelativeError(const at::Tensor& a, const at::Tensor& b) {
  return (a - b).abs().max().item<double>() / std::max(1e-12, b.abs().max().item<double>());
}

DitOptions SmallDit(int64_t in_dim, int64_t frames) {
  DitOptions o;
  o.in_dim = in_dim;
  o.frames = frames;
  o.d_model = 32;
  o.depth = 2;
  o.heads = 4;
  o.fast_linear = false;  // the reference is torch's own Linear (FastLinear has its own test below)
  return o;
}

TEST(FusedDit, DenoiserMatchesTheModule) {
  if (!HasDirectSgemm()) GTEST_SKIP() << "no cblas_sgemm in the loaded BLAS";
  PerKernel().Run([&] {
    torch::manual_seed(0);
    DitDenoiser denoiser(SmallDit(3, 9));
    RandomizeWeights(*denoiser, 0.2);
    ASSERT_TRUE(FusedDitDenoiser::Supported(*denoiser));
    FusedDitDenoiser fused(*denoiser);
    const at::Tensor x = torch::randn({5, 9, 3});
    const at::Tensor t = torch::rand({5});  // a different diffusion time per plan
    torch::NoGradGuard no_grad;
    const at::Tensor expected = denoiser->forward(x, t);
    EXPECT_LT(RelativeError(fused.Forward(x, t), expected), kRelativeTolerance);
    // Batch sizes change between calls (buffers grow and are reused); a smaller one after a larger.
    EXPECT_LT(RelativeError(fused.Forward(x.narrow(0, 1, 2), t.narrow(0, 1, 2)), expected.narrow(0, 1, 2)),
              kRelativeTolerance);
  });
}

// The denoiser's vector–Jacobian product (guidance on x̂_0) against autograd through the module.
TEST(FusedDit, DenoiserInputJacobianMatchesAutograd) {
  if (!HasDirectSgemm()) GTEST_SKIP() << "no cblas_sgemm in the loaded BLAS";
  PerKernel().Run([&] {
    torch::manual_seed(1);
    DitDenoiser denoiser(SmallDit(3, 9));
    RandomizeWeights(*denoiser, 0.2);
    for (at::Tensor& p : denoiser->parameters()) p.requires_grad_(false);
    FusedDitDenoiser fused(*denoiser);
    const at::Tensor x = torch::randn({4, 9, 3});
    const at::Tensor t = torch::rand({4});
    const at::Tensor v = torch::randn({4, 9, 3});
    RSD_EXPECT_ERROR(fused.BackwardInput(v), "needs a Forward");
    const at::Tensor eps = fused.Forward(x, t, /*record=*/true);
    const at::Tensor vjp = fused.BackwardInput(v);
    const at::Tensor input = x.clone().requires_grad_(true);
    const at::Tensor reference_eps = denoiser->forward(input, t);
    const at::Tensor reference = torch::autograd::grad({reference_eps}, {input}, {v})[0];
    EXPECT_LT(RelativeError(eps, reference_eps.detach()), kRelativeTolerance);
    EXPECT_LT(RelativeError(vjp, reference), kRelativeTolerance);
    fused.Forward(x, t);  // a forward without recording leaves nothing to differentiate
    RSD_EXPECT_ERROR(fused.BackwardInput(v), "needs a Forward");
  });
}

TEST(FusedDit, FollowsInPlaceWeightUpdates) {
  if (!HasDirectSgemm()) GTEST_SKIP() << "no cblas_sgemm in the loaded BLAS";
  PerKernel().Run([&] {
    torch::manual_seed(1);
    DitDenoiser denoiser(SmallDit(2, 5));
    RandomizeWeights(*denoiser, 0.2);
    FusedDitDenoiser fused(*denoiser);  // bound, and its weights packed, before they change
    const at::Tensor x = torch::randn({3, 5, 2});
    const at::Tensor t = torch::rand({3});
    torch::NoGradGuard no_grad;
    const at::Tensor before = fused.Forward(x, t);
    RandomizeWeights(*denoiser, 0.2);  // in place, like an optimizer step or EMA update
    const at::Tensor expected = denoiser->forward(x, t);
    ASSERT_GT(RelativeError(before, expected), 0.1);  // the update changed the function
    ASSERT_GT(expected.abs().max().item<double>(), 1e-3);  // the randomised output layer is live
    EXPECT_LT(RelativeError(fused.Forward(x, t), expected), kRelativeTolerance);
  });
}

TEST(FusedDit, ProductionShapeDenoiserMatches) {
  if (!HasDirectSgemm()) GTEST_SKIP() << "no cblas_sgemm in the loaded BLAS";
  PerKernel().Run([&] {
    // The benchmark's shape (d_model 256, 8 heads, 33 frames): leading dimensions and head offsets
    // that the small networks above do not exercise.
    torch::manual_seed(2);
    DitOptions o;
    o.in_dim = 4;
    o.frames = 33;
    o.fast_linear = false;
    DitDenoiser denoiser(o);
    RandomizeWeights(*denoiser, 0.05);
    FusedDitDenoiser fused(*denoiser);
    const at::Tensor x = torch::randn({2, 33, 4});
    const at::Tensor t = torch::rand({2});
    torch::NoGradGuard no_grad;
    EXPECT_LT(RelativeError(fused.Forward(x, t), denoiser->forward(x, t)), kRelativeTolerance);
  });
}

// A many-plan decision's forward pass and input gradient on two intra-op threads: LayerNorm,
// modulation, GELU, residuals and attention split into bands of rows and plans (40 plans × 33
// frames at d 64 is over ATen's grain), and the result is the one-thread result bit for bit and
// the module's to float rounding (a band writing another band's rows, or two threads sharing the
// attention backward's dS scratch, fails).
TEST(FusedDit, ManyPlansSameBitsOnTwoThreads) {
  if (!HasDirectSgemm()) GTEST_SKIP() << "no cblas_sgemm in the loaded BLAS";
  PerKernel().Run([&] {
    torch::manual_seed(3);
    DitOptions o;
    o.in_dim = 4;
    o.frames = 33;
    o.d_model = 64;
    o.heads = 4;
    o.fast_linear = false;
    DitDenoiser denoiser(o);
    RandomizeWeights(*denoiser, 0.1);
    for (at::Tensor& p : denoiser->parameters()) p.requires_grad_(false);
    FusedDitDenoiser fused(*denoiser);
    const at::Tensor x = torch::randn({40, 33, 4});
    const at::Tensor t = torch::rand({40});
    const at::Tensor v = torch::randn({40, 33, 4});
    const auto decide = [&](int threads) {
      const int before = at::get_num_threads();
      at::set_num_threads(threads);
      const at::Tensor eps = fused.Forward(x, t, /*record=*/true);
      const at::Tensor vjp = fused.BackwardInput(v);
      at::set_num_threads(before);
      return std::make_pair(eps, vjp);
    };
    const auto [eps1, vjp1] = decide(1);
    const auto [eps2, vjp2] = decide(2);
    EXPECT_TRUE(torch::equal(eps1, eps2));
    EXPECT_TRUE(torch::equal(vjp1, vjp2));
    const at::Tensor input = x.clone().requires_grad_(true);
    const at::Tensor reference_eps = denoiser->forward(input, t);
    const at::Tensor reference = torch::autograd::grad({reference_eps}, {input}, {v})[0];
    EXPECT_LT(RelativeError(eps2, reference_eps.detach()), kRelativeTolerance);
    EXPECT_LT(RelativeError(vjp2, reference), kRelativeTolerance);
  });
}

critic::QuantileCriticOptions SmallCritic(bool monotone) {
  critic::QuantileCriticOptions o;
  o.trunk = SmallDit(3, 7);
  o.trunk.depth = 1;
  o.quantiles = 16;
  o.monotone = monotone;
  return o;
}

TEST(FusedCritic, QuantilesMatchTheModuleSortedOrNot) {
  if (!HasDirectSgemm()) GTEST_SKIP() << "no cblas_sgemm in the loaded BLAS";
  PerKernel().Run([&] {
    for (const bool monotone : {true, false}) {
      torch::manual_seed(3);
      critic::QuantileCritic module(SmallCritic(monotone));
      RandomizeWeights(*module, 0.2);
      critic::FusedQuantileCritic fused(*module);
      const at::Tensor x = torch::randn({6, 7, 3});
      const at::Tensor t = torch::rand({6});
      torch::NoGradGuard no_grad;
      const at::Tensor expected = module->forward(x, t);
      EXPECT_LT(RelativeError(fused.Quantiles(x, t), expected), kRelativeTolerance) << "monotone " << monotone;
    }
  });
}

// The guide's gradient ∇_x ρ through the hand-written backward against autograd's, for a tail
// measure (a few quantiles carry all the weight: exercises the sort's permutation) and the mean.
TEST(FusedCritic, RiskGradientMatchesAutograd) {
  if (!HasDirectSgemm()) GTEST_SKIP() << "no cblas_sgemm in the loaded BLAS";
  PerKernel().Run([&] {
    torch::manual_seed(4);
    critic::QuantileCritic module(SmallCritic(true));
    RandomizeWeights(*module, 0.2);
    const at::Tensor x = torch::randn({4, 7, 3});
    const at::Tensor t = torch::rand({4});
    for (const char* spec : {"cvar:0.1", "mean", "upper:0.25"}) {
      critic::RiskGuide plain(module, risk::ParseRisk(spec), /*fused=*/false);
      critic::RiskGuide fused(module, risk::ParseRisk(spec), /*fused=*/true);
      ASSERT_FALSE(plain.fused());
      ASSERT_TRUE(fused.fused());
      const at::Tensor expected = plain.Gradient(x, t);
      const at::Tensor got = fused.Gradient(x, t);
      ASSERT_GT(expected.abs().max().item<double>(), 1e-4) << spec;
      EXPECT_LT(RelativeError(got, expected), kRelativeTolerance) << spec;
      EXPECT_TRUE(torch::equal(got.select(1, 0), torch::zeros({4, 3}))) << spec << ": frame 0 is the condition";
      EXPECT_LT(RelativeError(fused.Objective(x, t), plain.Objective(x, t)), kRelativeTolerance) << spec;
    }
    for (const auto& p : module->parameters()) EXPECT_FALSE(p.grad().defined());
  });
}

// A whole guided decision, fused against plain, from the same seed: the plans (20 DDIM steps, the
// rounding differences compounding through them), the critic's quantiles and the actions.
TEST(FusedPlanning, GuidedDecisionMatchesThePlainPath) {
  if (!HasDirectSgemm()) GTEST_SKIP() << "no cblas_sgemm in the loaded BLAS";
  PerKernel().Run([&] {
    agents::ModelOptions mo;
    mo.horizon = 8;
    mo.planner_d_model = mo.critic_d_model = 32;
    mo.planner_heads = mo.critic_heads = 4;
    mo.critic_depth = 1;
    mo.quantiles = 16;
    agents::TaskShape shape{3, 2, -1.0, 1.0,
                            data::Normalizer(std::vector<float>(3, 0.0F), std::vector<float>(3, 1.0F)),
                            data::ReturnScale{-10, 0}};
    agents::RsDiffuser model(mo, shape, 7);
    torch::manual_seed(5);
    RandomizeWeights(*model.planner_ema(), 0.1);
    RandomizeWeights(*model.critic(), 0.2);
    const at::Tensor obs = torch::randn({3, 3});

    const auto plan = [&](bool fused) {
      agents::PlanOptions po;
      po.risk = "cvar:0.1";
      po.sampler.guide_scale = 0.5;
      po.candidates = 2;
      po.fused = fused;
      model.SetPlanOptions(po);
      model.SetInferenceSeed(11);
      return model.Plan(obs);
    };
    const agents::PlanResult plain = plan(false);
    const agents::PlanResult fused = plan(true);
    EXPECT_LT(RelativeError(fused.plans, plain.plans), 1e-4);
    EXPECT_LT(RelativeError(fused.quantiles, plain.quantiles), 1e-4);
    EXPECT_LT(RelativeError(fused.actions, plain.actions), 1e-4);
  });
}

// FastLinear on `layer` against torch's own Linear: the value and the gradients of input, weight
// and bias for an upstream gradient drawn with x's leading shape.
void ExpectFastLinearMatchesTorch(torch::nn::Linear layer, const at::Tensor& x) {
  std::vector<int64_t> out_shape = x.sizes().vec();
  out_shape.back() = layer->weight.size(0);
  const at::Tensor upstream = torch::randn(out_shape);
  const at::Tensor expected = layer->forward(x);
  (expected * upstream).sum().backward();
  const at::Tensor dx = x.grad().clone(), dw = layer->weight.grad().clone(), db = layer->bias.grad().clone();
  x.grad().zero_();
  layer->zero_grad();

  const at::Tensor got = FastLinear(layer, x);
  EXPECT_LT(RelativeError(got, expected), kRelativeTolerance);
  (got * upstream).sum().backward();
  EXPECT_LT(RelativeError(x.grad(), dx), kRelativeTolerance);
  ASSERT_EQ(layer->weight.grad().sizes(), dw.sizes());
  EXPECT_LT(RelativeError(layer->weight.grad(), dw), kRelativeTolerance);
  EXPECT_LT(RelativeError(layer->bias.grad(), db), kRelativeTolerance);
}

// FastLinear (the training step's products) against torch's Linear, at a row count that leaves
// partial tiles and a partial k-block (the weight gradient sums over 900 rows in blocks of 256).
TEST(FastLinear, MatchesTorchLinearAndItsGradients) {
  if (!PackedKernelSupported(PackedKernel::kAvx512)) GTEST_SKIP() << "FastLinear's kernel needs AVX-512";
  torch::manual_seed(6);
  torch::nn::Linear layer(64, 96);
  const at::Tensor x = torch::randn({30, 30, 64}, torch::requires_grad());
  ExpectFastLinearMatchesTorch(layer, x);

  // An output width the kernel's 32-column panels do not divide is torch's Linear itself.
  torch::nn::Linear narrow(64, 4);
  EXPECT_TRUE(torch::equal(FastLinear(narrow, x), narrow->forward(x)));
}

// A narrow input (an MLP's first layer on [s, a]: 6 → 64) keeps the forward and the weight
// gradient on the kernel, the latter formed transposed; a transposition mix-up there gives a
// wrong-shaped or wrong-valued dW, which this catches.
TEST(FastLinear, NarrowInputMatchesTorchLinearAndItsGradients) {
  if (!PackedKernelSupported(PackedKernel::kAvx512)) GTEST_SKIP() << "FastLinear's kernel needs AVX-512";
  torch::manual_seed(7);
  torch::nn::Linear layer(6, 64);
  ExpectFastLinearMatchesTorch(layer, torch::randn({301, 6}, torch::requires_grad()));
}

// The training product split over two intra-op threads — by rows for a tall C, by 32-column
// panels for a wide one (the weight gradient) — gives the one-thread bits, and both are the
// exact product to float rounding (a task writing the wrong block or reading B's wrong columns
// fails by order 1). The same for BF16 products where the CPU has them (AMX-BF16 or AVX512-BF16:
// bands of rows, B rounded once on the calling thread), within BF16's rounding of the operands.
TEST(FastLinear, TrainingProductSameBitsOnTwoThreads) {
  if (!MatmulForTrainingSupported(32)) GTEST_SKIP() << "no AVX-512 packed training product on this CPU";
  torch::manual_seed(9);
  struct Shape {
    int64_t m, k, n;
    bool a_trans, b_trans;
  };
  std::vector<Products> products = {Products::kFp32};
  if (ActiveBf16Kernel() != Bf16Kernel::kNone) products.push_back(Products::kBf16);
  for (const Products p : products) {
    SetTrainingProducts(p);
    for (const Shape& c : {Shape{3333, 70, 96, false, true}, Shape{96, 3333, 256, true, false},
                           Shape{64, 3333, 256, true, true}}) {
      const std::string where = fmt::format("{} {}×{}×{}", ProductsName(p), c.m, c.k, c.n);
      const at::Tensor a = c.a_trans ? torch::randn({c.k, c.m}) : torch::randn({c.m, c.k});
      const at::Tensor b = c.b_trans ? torch::randn({c.n, c.k}) : torch::randn({c.k, c.n});
      const at::Tensor bias = torch::randn({c.n});
      const auto product = [&](int threads) {
        const int before = at::get_num_threads();
        at::set_num_threads(threads);
        at::Tensor out = torch::full({c.m, c.n}, std::nanf(""));
        MatmulForTraining(a.data_ptr<float>(), c.a_trans, a.size(1), b.data_ptr<float>(), c.b_trans, b.size(1),
                          c.m, c.k, c.n, bias.data_ptr<float>(), out.data_ptr<float>());
        at::set_num_threads(before);
        return out;
      };
      const at::Tensor one = product(1), two = product(2);
      EXPECT_TRUE(torch::equal(one, two)) << where;
      const at::Tensor a_op = (c.a_trans ? a.t() : a).to(at::kDouble);
      const at::Tensor b_op = (c.b_trans ? b.t() : b).to(at::kDouble);
      const at::Tensor exact = a_op.matmul(b_op) + bias.to(at::kDouble);
      if (p == Products::kFp32) {
        EXPECT_LT(RelativeError(one.to(at::kDouble), exact), kRelativeTolerance) << where;
      } else {
        const double bound = (a_op.abs().matmul(b_op.abs()) * std::ldexp(1.0, -7)).max().item<double>();
        EXPECT_LE((two.to(at::kDouble) - exact).abs().max().item<double>(), bound) << where;
      }
    }
  }
  SetTrainingProducts(Products::kFp32);
}

// nn::Mlp on FastLinear (the baselines' and SAC's networks) against the same Mlp on torch's
// Linear: output and every parameter's gradient, through a narrow first layer, a 32-wide hidden
// layer and a 1-wide head (which stays torch's).
TEST(FastLinear, MlpMatchesTheTorchMlp) {
  if (!PackedKernelSupported(PackedKernel::kAvx512)) GTEST_SKIP() << "FastLinear's kernel needs AVX-512";
  torch::manual_seed(8);
  MlpOptions options{/*in=*/7, /*hidden=*/96, /*out=*/1, /*hidden_layers=*/2, "relu"};
  Mlp fast(options);
  options.fast_linear = false;
  Mlp plain(options);
  {
    torch::NoGradGuard no_grad;
    const auto from = fast->named_parameters();
    for (auto& p : plain->named_parameters()) p.value().copy_(from[p.key()]);
  }
  const at::Tensor x = torch::randn({257, 7}, torch::requires_grad());
  const at::Tensor y_plain = plain->forward(x);
  y_plain.pow(2).sum().backward();
  const at::Tensor dx_plain = x.grad().clone();
  x.grad().zero_();
  const at::Tensor y_fast = fast->forward(x);
  y_fast.pow(2).sum().backward();
  EXPECT_LT(RelativeError(y_fast, y_plain), kRelativeTolerance);
  EXPECT_LT(RelativeError(x.grad(), dx_plain), kRelativeTolerance);
  const auto grads = plain->named_parameters();
  for (const auto& p : fast->named_parameters()) {
    EXPECT_LT(RelativeError(p.value().grad(), grads[p.key()].grad()), kRelativeTolerance) << p.key();
  }
}

}  // namespace
}  // namespace rsd::nn
