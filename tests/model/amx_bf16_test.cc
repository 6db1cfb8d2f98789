// The AMX-BF16 products (nn/amx_bf16.h) and the training-product switch (nn/packed_linear.h),
// within BF16's rounding of the exact products and exact on small integers (bf16_bound.h).
// Skipped (saying so) on CPUs without AMX-BF16.
#include <ATen/Parallel.h>
#include <torch/torch.h>

#include "rsd/core/error.h"
#include "rsd/nn/amx_bf16.h"
#include "rsd/nn/dit.h"
#include "rsd/nn/packed_linear.h"
#include "bf16_bound.h"
#include "test_util.h"

namespace rsd::nn {
namespace {

#define SKIP_WITHOUT_AMX()                                                         \
  if (!AmxBf16Available()) GTEST_SKIP() << "this CPU has no AMX-BF16 (or the OS refused its tile state)"

// op(A)·op(B) for row-major arrays stored as the kernel reads them.
at::Tensor Op(const at::Tensor& stored, bool trans) { return trans ? stored.t() : stored; }

struct Case {
  int64_t m, k, n;
  bool a_trans, b_trans;
  bool bias;
};

void ExpectWithinBf16Bound(const Case& c, bool integers) {
  torch::manual_seed(c.m * 131 + c.k * 17 + c.n);
  const at::Tensor a = c.a_trans ? DrawOperand(c.k, c.m, integers) : DrawOperand(c.m, c.k, integers);
  const at::Tensor b = c.b_trans ? DrawOperand(c.n, c.k, integers) : DrawOperand(c.k, c.n, integers);
  const at::Tensor bias = DrawOperand(1, c.n, integers).squeeze(0);
  at::Tensor out = torch::full({c.m, c.n}, std::nanf(""));
  AmxBf16Gemm(a.data_ptr<float>(), c.a_trans, a.size(1), b.data_ptr<float>(), c.b_trans, b.size(1), c.m, c.k, c.n,
              c.bias ? bias.data_ptr<float>() : nullptr, out.data_ptr<float>());
  ExpectBf16Product(out, Op(a, c.a_trans), Op(b, c.b_trans), c.bias ? bias : at::Tensor(), integers,
                    fmt::format("m {} k {} n {} a_trans {} b_trans {} bias {}", c.m, c.k, c.n, c.a_trans, c.b_trans,
                                c.bias));
}

// Shapes of the training step (n a multiple of 32) and odd ones (every size padded).
const Case kCases[] = {
    {4224, 64, 192, false, true, true},  // a preset layer's forward: X·Wᵀ + b
    {4224, 64, 64, false, false, false}, // its input gradient dY·W
    {64, 4224, 64, true, false, false},  // its weight gradient dYᵀ·X
    {37, 45, 32, false, false, true},    {33, 70, 96, true, true, false},
    {5, 3, 7, false, false, true},       {50, 33, 40, true, false, true},
};

TEST(AmxBf16, ProductsWithinBf16RoundingOfExact) {
  SKIP_WITHOUT_AMX();
  for (const Case& c : kCases) ExpectWithinBf16Bound(c, /*integers=*/false);
}

TEST(AmxBf16, ExactOnValuesBf16Holds) {
  SKIP_WITHOUT_AMX();
  for (const Case& c : kCases) ExpectWithinBf16Bound(c, /*integers=*/true);
}

// BF16 products are a real change of arithmetic: the result differs from FP32's (so the switch
// is not a no-op) but only within the bound above, and FP32 is restored.
TEST(AmxBf16, TrainingProductSwitchChangesOnlyRounding) {
  SKIP_WITHOUT_AMX();
  if (!MatmulForTrainingSupported(64)) GTEST_SKIP() << "no AVX-512 packed training product on this CPU";
  torch::manual_seed(9);
  const at::Tensor x = torch::randn({330, 64}), w = torch::randn({64, 64});
  at::Tensor fp32 = torch::empty({330, 64}), bf16 = torch::empty({330, 64});
  MatmulForTraining(x.data_ptr<float>(), false, 64, w.data_ptr<float>(), true, 64, 330, 64, 64, nullptr,
                    fp32.data_ptr<float>());
  SetTrainingProducts(Products::kBf16);
  MatmulForTraining(x.data_ptr<float>(), false, 64, w.data_ptr<float>(), true, 64, 330, 64, 64, nullptr,
                    bf16.data_ptr<float>());
  SetTrainingProducts(Products::kFp32);
  EXPECT_EQ(ActiveTrainingProducts(), Products::kFp32);
  const double difference = (fp32 - bf16).abs().max().item<double>();
  EXPECT_GT(difference, 0.0);
  EXPECT_LE(difference, (x.abs().matmul(w.abs().t()) * std::ldexp(1.0, -7)).max().item<double>());
}

// Products on several threads at once (the kernel's buffers and tile state are per thread).
TEST(AmxBf16, SameResultFromConcurrentThreads) {
  SKIP_WITHOUT_AMX();
  torch::manual_seed(10);
  const at::Tensor a = torch::randn({200, 96}), b = torch::randn({96, 64});
  at::Tensor one = torch::empty({200, 64});
  AmxBf16Gemm(a.data_ptr<float>(), false, 96, b.data_ptr<float>(), false, 64, 200, 96, 64, nullptr,
              one.data_ptr<float>());
  std::vector<at::Tensor> outs(8);
  for (auto& o : outs) o = torch::empty({200, 64});
  const int threads = at::get_num_threads();
  at::set_num_threads(2);
  at::parallel_for(0, 8, 1, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      AmxBf16Gemm(a.data_ptr<float>(), false, 96, b.data_ptr<float>(), false, 64, 200, 96, 64, nullptr,
                  outs[i].data_ptr<float>());
    }
  });
  at::set_num_threads(threads);
  for (const auto& o : outs) EXPECT_TRUE(torch::equal(o, one));
}

// The pre-packed B of the planning path gives the per-call kernel's very bits (same rounding,
// same tile order), for both of a layer's products and an odd row count.
TEST(AmxBf16, PrepackedOperandGivesTheSameBits) {
  SKIP_WITHOUT_AMX();
  torch::manual_seed(11);
  const at::Tensor w = torch::randn({96, 70}), bias = torch::randn({96});
  const at::Tensor x = torch::randn({37, 70}), dy = torch::randn({37, 96});
  at::Tensor direct = torch::empty({37, 96}), packed = torch::empty({37, 96});
  AmxBf16Gemm(x.data_ptr<float>(), false, 70, w.data_ptr<float>(), true, 70, 37, 70, 96, bias.data_ptr<float>(),
              direct.data_ptr<float>());
  AmxPackedB b;
  AmxPackB(w.data_ptr<float>(), true, 70, 70, 96, b);
  AmxBf16GemmPacked(x.data_ptr<float>(), 70, 37, b, bias.data_ptr<float>(), packed.data_ptr<float>());
  EXPECT_TRUE(torch::equal(direct, packed));
  at::Tensor dx_direct = torch::empty({37, 70}), dx_packed = torch::empty({37, 70});
  AmxBf16Gemm(dy.data_ptr<float>(), false, 96, w.data_ptr<float>(), false, 70, 37, 96, 70, nullptr,
              dx_direct.data_ptr<float>());
  AmxPackB(w.data_ptr<float>(), false, 70, 96, 70, b);
  AmxBf16GemmPacked(dy.data_ptr<float>(), 96, 37, b, nullptr, dx_packed.data_ptr<float>());
  EXPECT_TRUE(torch::equal(dx_direct, dx_packed));
}

// PackedLinear under SetPlanningProducts(kBf16): forward and input gradient within the BF16
// bound of the exact products and not equal to FP32's (the switch takes effect), a weight update
// re-packs (the version counter), and FP32 comes back bit for bit when switched off.
TEST(AmxBf16, PlanningProductsSwitchAndRepackOnWeightChange) {
  SKIP_WITHOUT_AMX();
  torch::manual_seed(12);
  torch::nn::Module holder;
  const torch::nn::Linear layer = holder.register_module("fc", torch::nn::Linear(64, 96));
  PackedLinear packed(BindLinear(holder, "fc"));
  const at::Tensor x = torch::randn({33, 64}), dy = torch::randn({33, 96});
  const auto forward = [&] {
    at::Tensor y = torch::empty({33, 96});
    packed.Forward(x.data_ptr<float>(), 33, y.data_ptr<float>());
    return y;
  };
  const auto backward = [&] {
    at::Tensor dx = torch::empty({33, 64});
    packed.BackwardInput(dy.data_ptr<float>(), 33, dx.data_ptr<float>());
    return dx;
  };
  const at::Tensor y32 = forward(), dx32 = backward();
  SetPlanningProducts(Products::kBf16);
  const auto within = [&](const at::Tensor& got, const at::Tensor& a, const at::Tensor& b_t, const at::Tensor& add) {
    const at::Tensor a64 = a.to(at::kDouble), b64 = b_t.to(at::kDouble);
    const at::Tensor exact = a64.matmul(b64) + add.to(at::kDouble);
    const at::Tensor bound = a64.abs().matmul(b64.abs()) * std::ldexp(1.0, -7) + 1e-6;
    return ((got.to(at::kDouble) - exact).abs() - bound).max().item<double>() <= 0.0;
  };
  const at::Tensor w = layer->weight.detach(), zero = torch::zeros({64});
  at::Tensor y16 = forward(), dx16 = backward();
  EXPECT_TRUE(within(y16, x, w.t(), layer->bias.detach()));
  EXPECT_TRUE(within(dx16, dy, w, zero));
  EXPECT_FALSE(torch::equal(y16, y32));
  {
    torch::NoGradGuard no_grad;
    layer->weight.mul_(-2.0);  // bumps the version: the packed BF16 copy must follow
  }
  y16 = forward();
  dx16 = backward();
  EXPECT_TRUE(within(y16, x, layer->weight.detach().t(), layer->bias.detach()));
  EXPECT_TRUE(within(dx16, dy, layer->weight.detach(), zero));
  SetPlanningProducts(Products::kFp32);
  EXPECT_EQ(ActivePlanningProducts(), Products::kFp32);
  {
    torch::NoGradGuard no_grad;
    layer->weight.div_(-2.0);
  }
  EXPECT_TRUE(torch::equal(forward(), y32));  // ×(−2) then ÷(−2) restores W exactly
}

TEST(AmxBf16, UnknownProductsNameIsRefusedWithTheChoices) {
  try {
    ParseProducts("fp16");
    ADD_FAILURE() << "fp16 accepted";
  } catch (const Error& e) {
    EXPECT_NE(e.message().find("use \"fp32\" or \"bf16\""), std::string::npos) << e.message();
  }
  EXPECT_EQ(ParseProducts("bf16"), Products::kBf16);
  EXPECT_STREQ(ProductsName(Products::kFp32), "fp32");
}

}  // namespace
}  // namespace rsd::nn
