// Matrix products in BF16 with FP32 accumulation on AVX512-BF16 (`vdpbf16ps`), for the fused
// planning path's products and the training step's, on CPUs that have the instruction but no AMX
// tiles (AMD Zen 4 / Zen 5).
//
// Why: one `vdpbf16ps` multiplies 16 pairs of BF16 values and adds both products to 16 FP32 sums —
// 64 FLOPs where an FP32 FMA does 32. Where it issues at the FMA's rate that is twice the FP32
// multiply-add peak: measured on an AMD EPYC Zen 5, 364–415 against 185–220 GFLOP/s per core
// (docs/results/speed_cpu.md, "AMD EPYC Zen 5"). On Intel's Xeons it issues on one port where
// FMAs use two, so it only matches FP32 there — but those Xeons have AMX, which nn/amx_bf16.h uses
// instead (packed_linear.h picks AMX first).
//
// Layout: B [k, n] is packed once into 32-column panels of BF16 *pairs* along k, [n / 32][⌈k/2⌉][32]
// of uint32 (low half B[2p, j], high half B[2p + 1, j]; an odd k's last pair has a zero high half),
// and each call rounds A's rows the same way, so a tile of 11 rows × 32 columns adds two k terms
// per instruction. n must be a multiple of 32 (Avx512Bf16Supports); m and k are any sizes ≥ 1.
//
// The training step's products (weights that change every step) use Avx512Bf16Gemm: B packed per
// call, A rounded per band of rows, k blocked so a panel block stays in L1.
//
// Numerics: as nn/amx_bf16.h — each operand rounded to BF16 (round to nearest even), products
// summed in FP32: |C − C_exact| ≤ 2⁻⁷·Σ_k |a_ik|·|b_kj| plus FP32 summation rounding
// (tests/model/avx512_bf16_test.cc). Session 18 first wrote this kernel (commit ab20998) and removed
// it after measuring it slower than FP32 on that Xeon.
//
//   rsd::nn::Bf16PairPanels w;
//   rsd::nn::Avx512Bf16PackB(weight, /*b_trans=*/true, in, in, out, w);   // B = Wᵀ, once
//   rsd::nn::Avx512Bf16GemmPacked(x, in, rows, w, bias, y);               // y = x·Wᵀ + bias
#pragma once

#include <cstdint>
#include <vector>

namespace rsd::nn {

// Whether this CPU runs AVX512-F and AVX512-BF16 (CPUID; no OS permission is needed).
bool Avx512Bf16Available();

// Whether a product of output width n runs here (32-column panels).
inline bool Avx512Bf16Supports(int64_t n) { return n > 0 && n % 32 == 0; }

// op(B) [k, n] rounded to BF16 pairs along k, in 32-column panels (layout above).
struct Bf16PairPanels {
  std::vector<uint32_t> pairs;  // [n / 32][(k + 1) / 2][32]
  int64_t k = 0, n = 0;
};
// op(B) is B ([k, n], stride ldb) or, with b_trans, the transpose of the stored [n, k] array.
// Throws rsd::Error when n is not a multiple of 32.
void Avx512Bf16PackB(const float* b, bool b_trans, int64_t ldb, int64_t k, int64_t n, Bf16PairPanels& packed);

// C[m, n] (row stride n) = A[m, k]·B (+ bias[n]), A row-major with stride lda, B packed above.
// Requires Avx512Bf16Available(). Rows are independent: a band of them gives the same bits.
void Avx512Bf16GemmPacked(const float* a, int64_t lda, int64_t m, const Bf16PairPanels& b, const float* bias,
                          float* c);

// C[m, n] (row stride n) = op(A)[m, k]·op(B)[k, n] (+ bias[n]), FP32 row-major in and out with
// the operands rounded to BF16: op(A) is A ([m, k], stride lda) or with a_trans the transpose of
// the stored [k, m] array; likewise B. n a multiple of 32, m and k any ≥ 1. Bands of C's rows run
// on the intra-op threads with the same bits as one thread. Requires Avx512Bf16Available().
void Avx512Bf16Gemm(const float* a, bool a_trans, int64_t lda, const float* b, bool b_trans, int64_t ldb, int64_t m,
                    int64_t k, int64_t n, const float* bias, float* c);

}  // namespace rsd::nn
