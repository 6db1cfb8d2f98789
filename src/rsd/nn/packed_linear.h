// PackedLinear: a Linear layer's products for the fused inference path, with the weight kept
// pre-packed for an AVX2 register-blocked kernel.
//
// Why: a one-plan decision multiplies 33-row activations by 256×1024-sized weights. A general
// sgemm repacks the weight on every call; at 33 rows that packing costs about a third of the
// product's time (perf: sgemm_incopy 13 % next to sgemm_kernel 37 % of a guided decision). The
// weights do not change between calls, so they are packed once — 16-column panels, k-major — and
// re-packed only when the module's tensor changes (its version counter or storage), which keeps
// the layer in step with training, EMA updates and checkpoint loads.
//
// The kernel computes 6×16 tiles with 12 AVX2 accumulators (FMA), the classic register block for
// this ISA. CPUs without AVX2+FMA, and widths that are not a multiple of 16, use Sgemm.
//
//   rsd::nn::PackedLinear fc1(rsd::nn::BindLinear(block, "fc1"));
//   fc1.Forward(x, rows, y);             // y = x·Wᵀ + b
//   fc1.BackwardInput(dy, rows, dx);     // dx = dy·W
#pragma once

#include <cstdint>
#include <vector>

#include "rsd/nn/fused_ops.h"

namespace rsd::nn {

class PackedLinear {
 public:
  PackedLinear() = default;
  explicit PackedLinear(LinearRef layer) : layer_(std::move(layer)) {}

  const LinearRef& layer() const { return layer_; }
  int64_t in() const { return layer_.in; }
  int64_t out() const { return layer_.out; }

  // y[rows, out] = x[rows, in]·Wᵀ + b.
  void Forward(const float* x, int64_t rows, float* y);
  // dx[rows, in] = dy[rows, out]·W.
  void BackwardInput(const float* dy, int64_t rows, float* dx);

  // Whether this CPU runs the packed kernel (else both calls use Sgemm).
  static bool KernelAvailable();

 private:
  struct Packing {
    std::vector<float> panels;  // [n / 16][k][16]
    int64_t version = -1;
    const void* storage = nullptr;
  };
  // (Re)packs B[k, n] = W (backward) or Wᵀ (forward) when the weight changed since the last pack.
  void Refresh(Packing& packing, bool transpose);

  LinearRef layer_;
  Packing forward_, backward_;
};

}  // namespace rsd::nn
