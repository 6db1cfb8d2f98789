// PackedLinear: a Linear layer's products for the fused inference path, with the weight kept
// pre-packed for register-blocked AVX-512 / AVX2 kernels.
//
// Why: a one-plan decision multiplies 33-row activations by 256×1024-sized weights. A general
// sgemm repacks the weight on every call; at 33 rows that packing costs about a third of the
// product's time (perf: sgemm_incopy 13 % next to sgemm_kernel 37 % of a guided decision). The
// weights do not change between calls, so they are packed once — 16- or 32-column panels, k-major — and
// re-packed only when the module's tensor changes (its version counter or storage), which keeps
// the layer in step with training, EMA updates and checkpoint loads.
//
// Kernels, picked at load time from what the CPU has: AVX-512 (11×32 tiles), AVX2+FMA (6×16
// tiles), else the BLAS. Widths that the panel does not divide fall back a step (to AVX2 for a
// multiple of 16, else the BLAS). These are rsd's own loops, so they do not depend on the kernel
// set OpenBLAS was told to use (OPENBLAS_CORETYPE); SetPackedKernel picks one for tests and benches.
// With SetPlanningProducts(Products::kBf16) the products take BF16 operands with FP32 sums instead,
// from a BF16 copy of the weight packed once per version: on AMX-BF16 tiles where the CPU has them
// (nn/amx_bf16.h), else with AVX512-BF16's `vdpbf16ps` (nn/avx512_bf16.h; widths of a multiple of
// 32 — the few narrower layers keep FP32). Large products are split into bands of rows on the
// intra-op threads; the bits do not depend on the thread count.
//
//   rsd::nn::PackedLinear fc1(rsd::nn::BindLinear(block, "fc1"));
//   fc1.Forward(x, rows, y);             // y = x·Wᵀ + b
//   fc1.BackwardInput(dy, rows, dx);     // dx = dy·W
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rsd/nn/amx_bf16.h"
#include "rsd/nn/avx512_bf16.h"
#include "rsd/nn/fused_ops.h"

namespace rsd::nn {

enum class PackedKernel { kAvx512, kAvx2, kBlas };

// The kernel PackedLinear uses now (the best this CPU runs, unless SetPackedKernel chose another).
PackedKernel ActivePackedKernel();
bool PackedKernelSupported(PackedKernel kernel);
// Process-wide; throws rsd::Error when this CPU cannot run `kernel`.
void SetPackedKernel(PackedKernel kernel);
const char* PackedKernelName(PackedKernel kernel);  // "avx512", "avx2", "blas"

// The training step's products, for weights that change every step (so B is packed per call,
// blocked along k): C[m, n] = op(A)[m, k]·op(B)[k, n] (+ bias[n]), row-major, where op(A) is A
// ([m, k], stride lda) or, with a_trans, the transpose of the stored [k, m] array; likewise B.
// AVX-512 only, and n a multiple of 32: check MatmulForTrainingSupported(n) first.
bool MatmulForTrainingSupported(int64_t n);

// The precision of MatmulForTraining's products, process-wide: FP32 (the default), or BF16 operands
// with FP32 sums on ActiveBf16Kernel() (AMX tiles, nn/amx_bf16.h, else AVX512-BF16,
// nn/avx512_bf16.h), for all three products of a layer (forward, input gradient, weight
// gradient). Setting kBf16 on a CPU with neither throws rsd::Error saying so. Runs report the
// setting (`train.products`).
enum class Products { kFp32, kBf16 };
void SetTrainingProducts(Products products);
Products ActiveTrainingProducts();
// "fp32" / "bf16", and back; throws rsd::Error naming the setting (`key`, e.g. "train.products")
// and the choices for any other name.
const char* ProductsName(Products products);
Products ParseProducts(const std::string& name, const std::string& key = "products");
void MatmulForTraining(const float* a, bool a_trans, int64_t lda, const float* b, bool b_trans, int64_t ldb,
                       int64_t m, int64_t k, int64_t n, const float* bias, float* c);

// The precision of PackedLinear's products (the fused planning path: a guided decision's forward
// passes and guidance gradients), process-wide and separate from training's: FP32 (the default), or
// BF16 operands with FP32 sums (ActiveBf16Kernel below), each weight rounded and packed once per
// version. kBf16 on a CPU with neither AMX-BF16 nor AVX512-BF16 throws rsd::Error saying so. Runs
// report it (`plan.products`, and the kernel as `bf16_kernel`).
void SetPlanningProducts(Products products);
Products ActivePlanningProducts();

// Which instructions run BF16 products: AMX-BF16 tiles (`tdpbf16ps`, Intel Sapphire Rapids and
// later, where the OS grants the tile state), else AVX512-BF16 (`vdpbf16ps`, e.g. AMD Zen 4 / 5),
// else none. AMX comes first: its tile does 16,384 FLOPs per instruction, and on the Xeons that
// have both, `vdpbf16ps` issues on one port and only matches FP32 (docs/results/speed_cpu.md).
// Both precisions' switches use it. SetBf16Kernel picks one for tests and benches, as does
// RSD_BF16_KERNEL=amx|avx512bf16 for a process (both throw rsd::Error when this CPU cannot run it);
// otherwise the best this CPU runs.
enum class Bf16Kernel { kNone, kAmx, kAvx512Bf16 };
Bf16Kernel ActiveBf16Kernel();
bool Bf16KernelSupported(Bf16Kernel kernel);
void SetBf16Kernel(Bf16Kernel kernel);
const char* Bf16KernelName(Bf16Kernel kernel);  // "none", "amx", "avx512bf16"

class PackedLinear {
 public:
  PackedLinear() = default;
  explicit PackedLinear(LinearRef layer) : layer_(std::move(layer)) {}

  const LinearRef& layer() const { return layer_; }
  int64_t in() const { return layer_.in; }
  int64_t out() const { return layer_.out; }

  // y[rows, out] = x[rows, in]·Wᵀ + b (BF16 products when SetPlanningProducts chose them).
  void Forward(const float* x, int64_t rows, float* y);
  // dx[rows, in] = dy[rows, out]·W.
  void BackwardInput(const float* dy, int64_t rows, float* dx);

 private:
  struct Packing {
    std::vector<float> panels;  // [n / panel][k][panel]
    int64_t version = -1;
    const void* storage = nullptr;
    int64_t panel = 0;
  };
  // (Re)packs B[k, n] = Wᵀ (forward) or W (backward) in `panel`-wide panels when the weight (its
  // version counter or storage) or the panel width changed since the last pack.
  void Refresh(Packing& packing, bool transpose, int64_t panel);
  // c = a·B (+ b for the forward) with the active kernel.
  void Multiply(Packing& packing, bool transpose, const float* a, int64_t rows, float* c);
  // The same product in BF16 (ActivePlanningProducts() == kBf16) on ActiveBf16Kernel(), B
  // packed in that kernel's BF16 pair layout.
  struct Bf16Packing {
    AmxPackedB amx;
    Bf16PairPanels avx512;
    int64_t version = -1;
    const void* storage = nullptr;
    Bf16Kernel kernel = Bf16Kernel::kNone;
  };
  void MultiplyBf16(Bf16Packing& packing, Bf16Kernel kernel, bool transpose, const float* a, int64_t rows, float* c);

  LinearRef layer_;
  Packing forward_, backward_;
  Bf16Packing bf16_forward_, bf16_backward_;
};

}  // namespace rsd::nn
