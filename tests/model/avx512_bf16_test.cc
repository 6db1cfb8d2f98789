// The AVX512-BF16 products (nn/avx512_bf16.h) and the planning path's choice of BF16 kernel
// (nn/packed_linear.h: AMX-BF16, else AVX512-BF16).
//
// Every product within BF16's rounding of the exact one and exact on small integers (bf16_bound.h),
// so a swapped pair (B[2p] and B[2p + 1] exchanged), a wrong panel offset, an odd k's padding or
// a dropped remainder tile fails by order 1. The kernel tests skip (saying so) on CPUs
// without AVX512-BF16; the refusal tests run everywhere.
#include <torch/torch.h>

#include <vector>

#include "rsd/core/error.h"
#include "rsd/nn/avx512_bf16.h"
#include "rsd/nn/dit.h"
#include "rsd/nn/packed_linear.h"
#include "bf16_bound.h"
#include "test_util.h"

namespace rsd::nn {
namespace {

#define SKIP_WITHOUT_AVX512_BF16() \
  if (!Avx512Bf16Available()) GTEST_SKIP() << "this CPU has no AVX512-BF16"

struct Case {
  int64_t m, k, n;
  bool b_trans, bias;
};

// Planner-sized products (33 frames × d 256, its 4× MLP), a 50-plan batch, odd k, rows that are
// no multiple of the 11-row tile or of the 66-row chunk, a single row and a single k term.
const Case kCases[] = {
    {33, 256, 1024, true, true}, {33, 1024, 256, false, false}, {1650, 64, 192, true, true},
    {37, 45, 32, false, true},   {70, 33, 96, true, false},     {5, 3, 64, false, true},
    {1, 1, 32, true, false},     {67, 17, 32, false, false},
};

void ExpectWithinBf16Bound(const Case& c, bool integers) {
  torch::manual_seed(c.m * 131 + c.k * 17 + c.n);
  const at::Tensor a = DrawOperand(c.m, c.k, integers);
  const at::Tensor b = c.b_trans ? DrawOperand(c.n, c.k, integers) : DrawOperand(c.k, c.n, integers);
  const at::Tensor bias = DrawOperand(1, c.n, integers).squeeze(0);
  Bf16PairPanels packed;
  Avx512Bf16PackB(b.data_ptr<float>(), c.b_trans, b.size(1), c.k, c.n, packed);
  at::Tensor out = torch::full({c.m, c.n}, std::nanf(""));
  Avx512Bf16GemmPacked(a.data_ptr<float>(), c.k, c.m, packed, c.bias ? bias.data_ptr<float>() : nullptr,
                       out.data_ptr<float>());
  ExpectBf16Product(out, a, c.b_trans ? b.t() : b, c.bias ? bias : at::Tensor(), integers,
                    fmt::format("m {} k {} n {} b_trans {} bias {}", c.m, c.k, c.n, c.b_trans, c.bias));
}

// The training step's product (B packed per call, k blocked by 256 pairs): every operand layout of
// a layer's three products, k beyond one block and odd, rows past the 66-row chunk.
struct TrainingCase {
  int64_t m, k, n;
  bool a_trans, b_trans, bias;
};
const TrainingCase kTrainingCases[] = {
    {4224, 64, 192, false, true, true},    // a layer's forward: X·Wᵀ + b
    {4224, 64, 64, false, false, false},   // its input gradient dY·W
    {64, 4224, 64, true, false, false},    // its weight gradient dYᵀ·X
    {37, 1031, 32, true, true, true},      {70, 513, 96, false, false, true},
    {5, 3, 32, true, false, false},
};

void ExpectTrainingProductWithinBound(const TrainingCase& c, bool integers) {
  torch::manual_seed(c.m * 7 + c.k * 3 + c.n);
  const at::Tensor a = c.a_trans ? DrawOperand(c.k, c.m, integers) : DrawOperand(c.m, c.k, integers);
  const at::Tensor b = c.b_trans ? DrawOperand(c.n, c.k, integers) : DrawOperand(c.k, c.n, integers);
  const at::Tensor bias = DrawOperand(1, c.n, integers).squeeze(0);
  at::Tensor out = torch::full({c.m, c.n}, std::nanf(""));
  Avx512Bf16Gemm(a.data_ptr<float>(), c.a_trans, a.size(1), b.data_ptr<float>(), c.b_trans, b.size(1), c.m, c.k,
                 c.n, c.bias ? bias.data_ptr<float>() : nullptr, out.data_ptr<float>());
  ExpectBf16Product(out, c.a_trans ? a.t() : a, c.b_trans ? b.t() : b, c.bias ? bias : at::Tensor(), integers,
                    fmt::format("m {} k {} n {} a_trans {} b_trans {} bias {}", c.m, c.k, c.n, c.a_trans, c.b_trans,
                                c.bias));
}

TEST(Avx512Bf16, TrainingProductsWithinBf16RoundingOfExact) {
  SKIP_WITHOUT_AVX512_BF16();
  for (const TrainingCase& c : kTrainingCases) ExpectTrainingProductWithinBound(c, /*integers=*/false);
}

TEST(Avx512Bf16, TrainingProductsExactOnValuesBf16Holds) {
  SKIP_WITHOUT_AVX512_BF16();
  for (const TrainingCase& c : kTrainingCases) ExpectTrainingProductWithinBound(c, /*integers=*/true);
}

// MatmulForTraining under SetTrainingProducts(kBf16) on every BF16 kernel this CPU runs: not FP32's
// result (the switch takes effect) but within the BF16 bound of it, and FP32 restored bit for bit.
TEST(Avx512Bf16, TrainingProductSwitchOnEveryBf16KernelThisCpuRuns) {
  if (!MatmulForTrainingSupported(64)) GTEST_SKIP() << "no AVX-512 packed training product on this CPU";
  const Bf16Kernel before = ActiveBf16Kernel();
  torch::manual_seed(9);
  const at::Tensor x = torch::randn({330, 64}), w = torch::randn({64, 64});
  const auto product = [&] {
    at::Tensor out = torch::empty({330, 64});
    MatmulForTraining(x.data_ptr<float>(), false, 64, w.data_ptr<float>(), true, 64, 330, 64, 64, nullptr,
                      out.data_ptr<float>());
    return out;
  };
  const at::Tensor fp32 = product();
  int kernels = 0;
  for (const Bf16Kernel kernel : {Bf16Kernel::kAmx, Bf16Kernel::kAvx512Bf16}) {
    if (!Bf16KernelSupported(kernel)) continue;
    ++kernels;
    SCOPED_TRACE(Bf16KernelName(kernel));
    SetBf16Kernel(kernel);
    SetTrainingProducts(Products::kBf16);
    const at::Tensor bf16 = product();
    SetTrainingProducts(Products::kFp32);
    const double difference = (fp32 - bf16).abs().max().item<double>();
    EXPECT_GT(difference, 0.0);
    EXPECT_LE(difference, (x.abs().matmul(w.abs().t()) * std::ldexp(1.0, -7)).max().item<double>());
    EXPECT_TRUE(torch::equal(product(), fp32));
  }
  SetBf16Kernel(before);
  if (kernels == 0) GTEST_SKIP() << "this CPU has neither AMX-BF16 nor AVX512-BF16";
}

TEST(Avx512Bf16, ProductsWithinBf16RoundingOfExact) {
  SKIP_WITHOUT_AVX512_BF16();
  for (const Case& c : kCases) ExpectWithinBf16Bound(c, /*integers=*/false);
}

TEST(Avx512Bf16, ExactOnValuesBf16Holds) {
  SKIP_WITHOUT_AVX512_BF16();
  for (const Case& c : kCases) ExpectWithinBf16Bound(c, /*integers=*/true);
}

// Rows are independent: a band of them (what each intra-op thread computes) gives the whole
// product's bits, wherever the band starts relative to the tiles and chunks.
TEST(Avx512Bf16, BandsOfRowsGiveTheSameBits) {
  SKIP_WITHOUT_AVX512_BF16();
  torch::manual_seed(13);
  const int64_t m = 100, k = 75, n = 64;
  const at::Tensor a = torch::randn({m, k}), b = torch::randn({k, n}), bias = torch::randn({n});
  Bf16PairPanels packed;
  Avx512Bf16PackB(b.data_ptr<float>(), false, n, k, n, packed);
  at::Tensor whole = torch::empty({m, n}), banded = torch::empty({m, n});
  Avx512Bf16GemmPacked(a.data_ptr<float>(), k, m, packed, bias.data_ptr<float>(), whole.data_ptr<float>());
  for (const auto& [first, count] : std::vector<std::pair<int64_t, int64_t>>{{0, 17}, {17, 60}, {77, 23}}) {
    Avx512Bf16GemmPacked(a.data_ptr<float>() + first * k, k, count, packed, bias.data_ptr<float>(),
                         banded.data_ptr<float>() + first * n);
  }
  EXPECT_TRUE(torch::equal(whole, banded));
}

TEST(Avx512Bf16, WidthThatIsNoMultipleOf32IsRefused) {
  SKIP_WITHOUT_AVX512_BF16();
  const std::vector<float> b(3 * 40, 1.0F);
  Bf16PairPanels packed;
  try {
    Avx512Bf16PackB(b.data(), false, 40, 3, 40, packed);
    ADD_FAILURE() << "n = 40 accepted";
  } catch (const Error& e) {
    EXPECT_NE(e.message().find("40 is not a multiple of 32"), std::string::npos) << e.message();
  }
}

// PackedLinear under SetPlanningProducts(kBf16) on every BF16 kernel this CPU runs: forward and
// input gradient within the BF16 bound and unequal to FP32's (the switch takes effect), a weight
// update re-packs (its version counter), a layer too narrow for vdpbf16ps's panels keeps FP32's
// bits, and FP32 comes back bit for bit when switched off.
TEST(Avx512Bf16, PlanningProductsOnEveryBf16KernelThisCpuRuns) {
  std::vector<Bf16Kernel> kernels;
  for (const Bf16Kernel k : {Bf16Kernel::kAmx, Bf16Kernel::kAvx512Bf16}) {
    if (Bf16KernelSupported(k)) kernels.push_back(k);
  }
  if (kernels.empty()) GTEST_SKIP() << "this CPU has neither AMX-BF16 nor AVX512-BF16";
  const Bf16Kernel before = ActiveBf16Kernel();
  torch::manual_seed(12);
  torch::nn::Module holder;
  const torch::nn::Linear layer = holder.register_module("fc", torch::nn::Linear(64, 96));
  const torch::nn::Linear narrow = holder.register_module("head", torch::nn::Linear(64, 4));
  PackedLinear packed(BindLinear(holder, "fc")), packed_narrow(BindLinear(holder, "head"));
  const at::Tensor x = torch::randn({33, 64}), dy = torch::randn({33, 96});
  const auto forward = [&](PackedLinear& l) {
    at::Tensor y = torch::empty({33, l.out()});
    l.Forward(x.data_ptr<float>(), 33, y.data_ptr<float>());
    return y;
  };
  const auto backward = [&] {
    at::Tensor dx = torch::empty({33, 64});
    packed.BackwardInput(dy.data_ptr<float>(), 33, dx.data_ptr<float>());
    return dx;
  };
  const auto within = [&](const at::Tensor& got, const at::Tensor& a, const at::Tensor& b_t, const at::Tensor& add) {
    const at::Tensor a64 = a.to(at::kDouble), b64 = b_t.to(at::kDouble);
    const at::Tensor exact = a64.matmul(b64) + add.to(at::kDouble);
    const at::Tensor bound = a64.abs().matmul(b64.abs()) * std::ldexp(1.0, -7) + 1e-6;
    return ((got.to(at::kDouble) - exact).abs() - bound).max().item<double>() <= 0.0;
  };
  const at::Tensor y32 = forward(packed), dx32 = backward(), narrow32 = forward(packed_narrow);
  const at::Tensor zero = torch::zeros({64});
  for (const Bf16Kernel kernel : kernels) {
    SCOPED_TRACE(Bf16KernelName(kernel));
    SetBf16Kernel(kernel);
    SetPlanningProducts(Products::kBf16);
    at::Tensor y16 = forward(packed), dx16 = backward();
    EXPECT_TRUE(within(y16, x, layer->weight.detach().t(), layer->bias.detach()));
    EXPECT_TRUE(within(dx16, dy, layer->weight.detach(), zero));
    EXPECT_FALSE(torch::equal(y16, y32));
    if (kernel == Bf16Kernel::kAvx512Bf16) {
      EXPECT_TRUE(torch::equal(forward(packed_narrow), narrow32));
    }
    {
      torch::NoGradGuard no_grad;
      layer->weight.mul_(-2.0);  // bumps the version: the packed BF16 copy must follow
    }
    y16 = forward(packed);
    dx16 = backward();
    EXPECT_TRUE(within(y16, x, layer->weight.detach().t(), layer->bias.detach()));
    EXPECT_TRUE(within(dx16, dy, layer->weight.detach(), zero));
    SetPlanningProducts(Products::kFp32);
    {
      torch::NoGradGuard no_grad;
      layer->weight.div_(-2.0);  // ×(−2) then ÷(−2) restores W exactly
    }
    EXPECT_TRUE(torch::equal(forward(packed), y32));
    EXPECT_TRUE(torch::equal(backward(), dx32));
  }
  SetBf16Kernel(before);
}

// With no BF16 kernel (any CPU can be told so), BF16 products are refused for planning and for
// training, each naming its setting, both instruction sets and the way out.
TEST(Avx512Bf16, Bf16ProductsWithoutTheirKernelAreRefusedSayingWhy) {
  const Bf16Kernel before = ActiveBf16Kernel();
  SetBf16Kernel(Bf16Kernel::kNone);
  const auto expect_refused = [](const auto& set, const char* key) {
    try {
      set();
      ADD_FAILURE() << key << " = bf16 accepted without a BF16 kernel";
    } catch (const Error& e) {
      EXPECT_NE(e.message().find(key), std::string::npos) << e.message();
      EXPECT_NE(e.message().find("AVX512-BF16"), std::string::npos) << e.message();
      EXPECT_NE(e.message().find("use \"fp32\""), std::string::npos) << e.message();
    }
  };
  expect_refused([] { SetPlanningProducts(Products::kBf16); }, "plan.products");
  expect_refused([] { SetTrainingProducts(Products::kBf16); }, "train.products");
  EXPECT_EQ(ActivePlanningProducts(), Products::kFp32);
  EXPECT_EQ(ActiveTrainingProducts(), Products::kFp32);
  SetBf16Kernel(before);
  EXPECT_STREQ(Bf16KernelName(Bf16Kernel::kAvx512Bf16), "avx512bf16");
}

}  // namespace
}  // namespace rsd::nn
