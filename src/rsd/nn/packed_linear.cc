#include "rsd/nn/packed_linear.h"

#include <immintrin.h>

#include <algorithm>

namespace rsd::nn {
namespace {

constexpr int64_t kPanel = 16;  // columns per panel: two 8-float AVX registers
constexpr int kTileRows = 6;    // rows per tile: 6 × 2 accumulators + 2 panel loads + 1 broadcast ≤ 16 registers

// One tile: C[R, 16] = A[R, k]·panel[k, 16] (+ bias[16]). The accumulators are named variables,
// not an array: GCC keeps an array of __m256 in memory and stores all of it on every k step, which
// halved this kernel's rate (measured: 56 against OpenBLAS's 68 GFLOP/s at 33 rows).
template <int R>
__attribute__((target("avx2,fma"))) inline void Tile(const float* a, int64_t lda, const float* panel, int64_t k,
                                                      const float* bias, float* c, int64_t ldc) {
  static_assert(R >= 1 && R <= kTileRows);
  const __m256 init0 = bias != nullptr ? _mm256_loadu_ps(bias) : _mm256_setzero_ps();
  const __m256 init1 = bias != nullptr ? _mm256_loadu_ps(bias + 8) : _mm256_setzero_ps();
  __m256 c00 = init0, c01 = init1, c10 = init0, c11 = init1, c20 = init0, c21 = init1;
  __m256 c30 = init0, c31 = init1, c40 = init0, c41 = init1, c50 = init0, c51 = init1;
#define RSD_TILE_ROW(r)                                           \
  if constexpr (R > (r)) {                                        \
    const __m256 av = _mm256_broadcast_ss(a + (r) * lda + p);     \
    c##r##0 = _mm256_fmadd_ps(av, b0, c##r##0);                   \
    c##r##1 = _mm256_fmadd_ps(av, b1, c##r##1);                   \
  }
  for (int64_t p = 0; p < k; ++p) {
    const __m256 b0 = _mm256_loadu_ps(panel + p * kPanel);
    const __m256 b1 = _mm256_loadu_ps(panel + p * kPanel + 8);
    RSD_TILE_ROW(0) RSD_TILE_ROW(1) RSD_TILE_ROW(2) RSD_TILE_ROW(3) RSD_TILE_ROW(4) RSD_TILE_ROW(5)
  }
#undef RSD_TILE_ROW
#define RSD_STORE_ROW(r)                                          \
  if constexpr (R > (r)) {                                        \
    _mm256_storeu_ps(c + (r) * ldc, c##r##0);                     \
    _mm256_storeu_ps(c + (r) * ldc + 8, c##r##1);                 \
  }
  RSD_STORE_ROW(0) RSD_STORE_ROW(1) RSD_STORE_ROW(2) RSD_STORE_ROW(3) RSD_STORE_ROW(4) RSD_STORE_ROW(5)
#undef RSD_STORE_ROW
}

// C[rows, n] = A[rows, k]·B[k, n] (+ bias) with B packed as [n / 16][k][16]. Each panel (k·64
// bytes) stays in cache while the row tiles of one chunk pass over it; chunks of kChunkRows rows
// keep that part of A in cache across the panels.
__attribute__((target("avx2,fma"))) void PackedGemmRows(const float* a, int64_t rows, int64_t k,
                                                        const float* panels, int64_t n, const float* bias,
                                                        float* c) {
  for (int64_t q = 0; q < n / kPanel; ++q) {
    const float* panel = panels + q * k * kPanel;
    const float* b = bias != nullptr ? bias + q * kPanel : nullptr;
    float* cq = c + q * kPanel;
    int64_t r = 0;
    for (; r + kTileRows <= rows; r += kTileRows) Tile<kTileRows>(a + r * k, k, panel, k, b, cq + r * n, n);
    switch (rows - r) {
      case 5: Tile<5>(a + r * k, k, panel, k, b, cq + r * n, n); break;
      case 4: Tile<4>(a + r * k, k, panel, k, b, cq + r * n, n); break;
      case 3: Tile<3>(a + r * k, k, panel, k, b, cq + r * n, n); break;
      case 2: Tile<2>(a + r * k, k, panel, k, b, cq + r * n, n); break;
      case 1: Tile<1>(a + r * k, k, panel, k, b, cq + r * n, n); break;
      default: break;
    }
  }
}

constexpr int64_t kChunkRows = 8 * kTileRows;

void PackedGemm(const float* a, int64_t rows, int64_t k, const float* panels, int64_t n, const float* bias,
                float* c) {
  for (int64_t r = 0; r < rows; r += kChunkRows) {
    PackedGemmRows(a + r * k, std::min(kChunkRows, rows - r), k, panels, n, bias, c + r * n);
  }
}

}  // namespace

bool PackedLinear::KernelAvailable() {
  static const bool available = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return available;
}

void PackedLinear::Refresh(Packing& packing, bool transpose) {
  const at::Tensor& w = layer_.weight;
  if (packing.version == w._version() && packing.storage == w.data_ptr()) return;
  const int64_t out = layer_.out, in = layer_.in;
  // B[k, n]: Wᵀ (k = in, n = out) for the forward, W (k = out, n = in) for the input gradient.
  const int64_t k = transpose ? in : out, n = transpose ? out : in;
  packing.panels.resize(static_cast<size_t>(k * n));
  const float* src = w.data_ptr<float>();
  for (int64_t q = 0; q < n / kPanel; ++q) {
    float* panel = packing.panels.data() + q * k * kPanel;
    for (int64_t p = 0; p < k; ++p) {
      for (int64_t col = 0; col < kPanel; ++col) {
        const int64_t j = q * kPanel + col;
        panel[p * kPanel + col] = transpose ? src[j * in + p] : src[p * in + j];
      }
    }
  }
  packing.version = w._version();
  packing.storage = w.data_ptr();
}

void PackedLinear::Forward(const float* x, int64_t rows, float* y) {
  if (!KernelAvailable() || layer_.out % kPanel != 0) {
    LinearForward(x, rows, layer_, y);
    return;
  }
  Refresh(forward_, /*transpose=*/true);
  PackedGemm(x, rows, layer_.in, forward_.panels.data(), layer_.out, layer_.bias.data_ptr<float>(), y);
}

void PackedLinear::BackwardInput(const float* dy, int64_t rows, float* dx) {
  if (!KernelAvailable() || layer_.in % kPanel != 0) {
    LinearBackwardInput(dy, rows, layer_, dx);
    return;
  }
  Refresh(backward_, /*transpose=*/false);
  PackedGemm(dy, rows, layer_.out, backward_.panels.data(), layer_.in, nullptr, dx);
}

}  // namespace rsd::nn
