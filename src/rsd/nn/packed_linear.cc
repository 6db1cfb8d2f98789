#include "rsd/nn/packed_linear.h"

#include <ATen/Parallel.h>
#include <immintrin.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <string>
#include <type_traits>
#include <utility>

#include "rsd/core/error.h"
#include "rsd/nn/amx_bf16.h"
#include "rsd/nn/avx512_tile.h"
#include "rsd/nn/parallel_bands.h"

namespace rsd::nn {
namespace {

// Tiles: R rows × 2 vector registers of columns, the accumulators named variables rather than an
// array — GCC keeps an array of vectors in memory and stores all of it on every k step, which
// halved the AVX2 kernel's rate (56 against OpenBLAS's 68 GFLOP/s at 33 rows; 90–100 named).
//   AVX2:    16-column panels, 6-row tiles: 12 accumulators + 2 panel loads + 1 broadcast ≤ 16 registers.
//   AVX-512: 32-column panels, 11-row tiles: 22 accumulators + 3 ≤ 32 registers, and a plan's
//            33 frames are exactly three tiles.
constexpr int64_t kAvx2Panel = 16;
constexpr int kAvx2TileRows = 6;
constexpr int64_t kAvx512Panel = 32;
constexpr int kAvx512TileRows = 11;

// The AVX2 tile's rows (the AVX-512 tiles' accumulators: nn/avx512_tile.h).
#define RSD_FOR_ROWS(M) M(0) M(1) M(2) M(3) M(4) M(5)

// C[R, 16] = A[R, k]·panel[k, 16] (+ bias[16]).
template <int R>
__attribute__((target("avx2,fma"))) inline void TileAvx2(const float* a, int64_t lda, const float* panel,
                                                          int64_t k, const float* bias, float* c, int64_t ldc) {
  static_assert(R >= 1 && R <= kAvx2TileRows);
  const __m256 init0 = bias != nullptr ? _mm256_loadu_ps(bias) : _mm256_setzero_ps();
  const __m256 init1 = bias != nullptr ? _mm256_loadu_ps(bias + 8) : _mm256_setzero_ps();
#define RSD_DECLARE(r) [[maybe_unused]] __m256 c##r##0 = init0, c##r##1 = init1;
  RSD_FOR_ROWS(RSD_DECLARE)
#undef RSD_DECLARE
  for (int64_t p = 0; p < k; ++p) {
    const __m256 b0 = _mm256_loadu_ps(panel + p * kAvx2Panel);
    const __m256 b1 = _mm256_loadu_ps(panel + p * kAvx2Panel + 8);
#define RSD_ROW(r)                                            \
  if constexpr (R > (r)) {                                    \
    const __m256 av = _mm256_broadcast_ss(a + (r) * lda + p); \
    c##r##0 = _mm256_fmadd_ps(av, b0, c##r##0);               \
    c##r##1 = _mm256_fmadd_ps(av, b1, c##r##1);               \
  }
    RSD_FOR_ROWS(RSD_ROW)
#undef RSD_ROW
  }
#define RSD_STORE(r)                              \
  if constexpr (R > (r)) {                        \
    _mm256_storeu_ps(c + (r) * ldc, c##r##0);     \
    _mm256_storeu_ps(c + (r) * ldc + 8, c##r##1); \
  }
  RSD_FOR_ROWS(RSD_STORE)
#undef RSD_STORE
}

// C[R, 32] = A[R, k]·panel[k, 32] (+ bias[32]), or C += … when load_c. A is read as a[r·lda + p],
// or as a[p·lda + r] (the transpose of what is stored) with kATransposed — the training step's
// weight gradient dW = dYᵀ·X reads dY that way.
template <int R, bool kATransposed = false>
__attribute__((target("avx512f"))) inline void TileAvx512(const float* a, int64_t lda, const float* panel,
                                                           int64_t k, const float* bias, float* c, int64_t ldc,
                                                           bool load_c = false) {
  static_assert(R >= 1 && R <= kAvx512TileRows);
  RSD_AVX512_TILE_BEGIN
  for (int64_t p = 0; p < k; ++p) {
    const __m512 b0 = _mm512_loadu_ps(panel + p * kAvx512Panel);
    const __m512 b1 = _mm512_loadu_ps(panel + p * kAvx512Panel + 16);
#define RSD_ROW(r)                                                                      \
  if constexpr (R > (r)) {                                                              \
    const __m512 av = _mm512_set1_ps(kATransposed ? a[p * lda + (r)] : a[(r) * lda + p]); \
    c##r##0 = _mm512_fmadd_ps(av, b0, c##r##0);                                         \
    c##r##1 = _mm512_fmadd_ps(av, b1, c##r##1);                                         \
  }
    RSD_AVX512_TILE_ROWS(RSD_ROW)
#undef RSD_ROW
  }
  RSD_AVX512_TILE_END
}

#undef RSD_FOR_ROWS

// Rows in a chunk: that part of A stays in cache while every panel passes over it.
constexpr int64_t kChunkRows = 66;

template <int... I, typename TileFn, typename... Args>
void TileRemainder(int rows, std::integer_sequence<int, I...> /*unused*/, const TileFn& tile, Args... args) {
  ((rows == I + 1 ? tile(std::integral_constant<int, I + 1>{}, args...) : void()), ...);
}

// C[rows, n] = A[rows, k]·B[k, n] (+ bias), B packed as [n / panel][k][panel].
template <int64_t kPanel, int kTileRows, typename TileFn>
void PackedGemm(const float* a, int64_t rows, int64_t k, const float* panels, int64_t n, const float* bias,
                float* c, const TileFn& tile) {
  for (int64_t r0 = 0; r0 < rows; r0 += kChunkRows) {
    const int64_t r1 = std::min(rows, r0 + kChunkRows);
    for (int64_t q = 0; q < n / kPanel; ++q) {
      const float* panel = panels + q * k * kPanel;
      const float* b = bias != nullptr ? bias + q * kPanel : nullptr;
      int64_t r = r0;
      for (; r + kTileRows <= r1; r += kTileRows) {
        tile(std::integral_constant<int, kTileRows>{}, a + r * k, k, panel, b, c + r * n + q * kPanel, n);
      }
      // Remainder rows: one tile of the rows left (templates need a constant; dispatch over them).
      TileRemainder(static_cast<int>(r1 - r), std::make_integer_sequence<int, kTileRows - 1>{}, tile,
                    a + r * k, k, panel, b, c + r * n + q * kPanel, n);
    }
  }
}

__attribute__((target("avx2,fma"))) void PackedGemmAvx2(const float* a, int64_t rows, int64_t k,
                                                        const float* panels, int64_t n, const float* bias,
                                                        float* c) {
  PackedGemm<kAvx2Panel, kAvx2TileRows>(
      a, rows, k, panels, n, bias, c,
      [](auto r, const float* ta, int64_t lda, const float* panel, const float* b, float* tc, int64_t ldc)
          __attribute__((target("avx2,fma"))) { TileAvx2<decltype(r)::value>(ta, lda, panel, lda, b, tc, ldc); });
}

__attribute__((target("avx512f"))) void PackedGemmAvx512(const float* a, int64_t rows, int64_t k,
                                                         const float* panels, int64_t n, const float* bias,
                                                         float* c) {
  PackedGemm<kAvx512Panel, kAvx512TileRows>(
      a, rows, k, panels, n, bias, c,
      [](auto r, const float* ta, int64_t lda, const float* panel, const float* b, float* tc, int64_t ldc)
          __attribute__((target("avx512f"))) { TileAvx512<decltype(r)::value>(ta, lda, panel, lda, b, tc, ldc); });
}

// The training-step product (see MatmulForTraining): k is blocked so each packed panel block
// (kBlockK × 32 floats, 32 KB) stays in L1 while every row tile passes over it.
constexpr int64_t kBlockK = 256;

template <bool kATransposed>
__attribute__((target("avx512f"))) void BlockedGemmAvx512(const float* a, int64_t lda, const float* b, bool b_trans,
                                                          int64_t ldb, int64_t m, int64_t k, int64_t n,
                                                          const float* bias, float* c, int64_t ldc,
                                                          std::vector<float>& scratch) {
  scratch.resize(static_cast<size_t>(std::min(k, kBlockK) * n));
  for (int64_t kb = 0; kb < k; kb += kBlockK) {
    const int64_t kc = std::min(kBlockK, k - kb);
    // Pack B[kb : kb + kc, :] as [n / 32][kc][32].
    for (int64_t q = 0; q < n / kAvx512Panel; ++q) {
      float* dst = scratch.data() + q * kc * kAvx512Panel;
      for (int64_t p = 0; p < kc; ++p) {
        for (int64_t col = 0; col < kAvx512Panel; ++col) {
          const int64_t j = q * kAvx512Panel + col;
          dst[p * kAvx512Panel + col] = b_trans ? b[j * ldb + kb + p] : b[(kb + p) * ldb + j];
        }
      }
    }
    const bool load_c = kb > 0;
    for (int64_t r0 = 0; r0 < m; r0 += kChunkRows) {
      const int64_t r1 = std::min(m, r0 + kChunkRows);
      for (int64_t q = 0; q < n / kAvx512Panel; ++q) {
        const float* panel = scratch.data() + q * kc * kAvx512Panel;
        const float* bq = bias != nullptr && !load_c ? bias + q * kAvx512Panel : nullptr;
        const auto tile = [&](auto rows, int64_t r) __attribute__((target("avx512f"))) {
          const float* at = kATransposed ? a + kb * lda + r : a + r * lda + kb;
          TileAvx512<decltype(rows)::value, kATransposed>(at, lda, panel, kc, bq, c + r * ldc + q * kAvx512Panel, ldc,
                                                          load_c);
        };
        int64_t r = r0;
        for (; r + kAvx512TileRows <= r1; r += kAvx512TileRows) tile(std::integral_constant<int, kAvx512TileRows>{}, r);
        TileRemainder(static_cast<int>(r1 - r), std::make_integer_sequence<int, kAvx512TileRows - 1>{}, tile, r);
      }
    }
  }
}

PackedKernel DetectKernel() {
  if (__builtin_cpu_supports("avx512f")) return PackedKernel::kAvx512;
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return PackedKernel::kAvx2;
  return PackedKernel::kBlas;
}

// The kernel in use; kUnset until the first call resolves it from the CPU and RSD_KERNELS.
constexpr int kUnset = -1;
std::atomic<int> g_kernel{kUnset};

// RSD_KERNELS=avx512|avx2|blas forces one kernel set for the whole process (CI runs the suite
// under each, so the AVX2 and BLAS paths are exercised on an AVX-512 machine too); unset or
// empty means the best this CPU runs.
PackedKernel InitialKernel() {
  const char* env = std::getenv("RSD_KERNELS");
  if (env == nullptr || *env == '\0') return DetectKernel();
  const std::string name(env);
  for (const PackedKernel k : {PackedKernel::kAvx512, PackedKernel::kAvx2, PackedKernel::kBlas}) {
    if (name != PackedKernelName(k)) continue;
    RSD_CHECK(PackedKernelSupported(k), "RSD_KERNELS={}: this CPU cannot run that kernel set; unset RSD_KERNELS "
              "or pick one it runs ({})", name, DetectKernel() == PackedKernel::kAvx512 ? "avx512, avx2, blas"
              : DetectKernel() == PackedKernel::kAvx2 ? "avx2, blas" : "blas");
    return k;
  }
  RSD_FAIL("RSD_KERNELS='{}' is unknown; use avx512, avx2 or blas (or unset it)", name);
}

// The kernel stored in `slot`, resolved by `initial()` on the first call (a racing first call
// keeps whichever value was stored first).
template <typename Kernel, typename Initial>
Kernel ResolveOnce(std::atomic<int>& slot, const Initial& initial) {
  int k = slot.load();
  if (k == kUnset) {
    k = static_cast<int>(initial());
    int expected = kUnset;
    if (!slot.compare_exchange_strong(expected, k)) k = expected;
  }
  return static_cast<Kernel>(k);
}

PackedKernel LoadKernel() { return ResolveOnce<PackedKernel>(g_kernel, InitialKernel); }

int64_t PanelWidth(PackedKernel kernel) {
  return kernel == PackedKernel::kAvx512 ? kAvx512Panel : kernel == PackedKernel::kAvx2 ? kAvx2Panel : 0;
}

}  // namespace

PackedKernel ActivePackedKernel() { return LoadKernel(); }

bool PackedKernelSupported(PackedKernel kernel) {
  switch (kernel) {
    case PackedKernel::kAvx512: return DetectKernel() == PackedKernel::kAvx512;
    case PackedKernel::kAvx2: return DetectKernel() != PackedKernel::kBlas;
    case PackedKernel::kBlas: return true;
  }
  return false;
}

void SetPackedKernel(PackedKernel kernel) {
  RSD_CHECK(PackedKernelSupported(kernel), "this CPU cannot run the {} kernel", PackedKernelName(kernel));
  g_kernel.store(static_cast<int>(kernel));
}

const char* PackedKernelName(PackedKernel kernel) {
  switch (kernel) {
    case PackedKernel::kAvx512: return "avx512";
    case PackedKernel::kAvx2: return "avx2";
    case PackedKernel::kBlas: return "blas";
  }
  return "?";
}

void PackedLinear::Refresh(Packing& packing, bool transpose, int64_t panel) {
  const at::Tensor& w = layer_.weight;
  if (packing.version == w._version() && packing.storage == w.data_ptr() && packing.panel == panel) return;
  const int64_t out = layer_.out, in = layer_.in;
  // B[k, n]: Wᵀ (k = in, n = out) for the forward, W (k = out, n = in) for the input gradient.
  const int64_t k = transpose ? in : out, n = transpose ? out : in;
  packing.panels.resize(static_cast<size_t>(k * n));
  const float* src = w.data_ptr<float>();
  for (int64_t q = 0; q < n / panel; ++q) {
    float* dst = packing.panels.data() + q * k * panel;
    for (int64_t p = 0; p < k; ++p) {
      for (int64_t col = 0; col < panel; ++col) {
        const int64_t j = q * panel + col;
        dst[p * panel + col] = transpose ? src[j * in + p] : src[p * in + j];
      }
    }
  }
  packing.version = w._version();
  packing.storage = w.data_ptr();
  packing.panel = panel;
}

void PackedLinear::MultiplyBf16(Bf16Packing& packing, Bf16Kernel kernel, bool transpose, const float* a,
                                int64_t rows, float* c) {
  const at::Tensor& w = layer_.weight;
  const int64_t out = layer_.out, in = layer_.in;
  // B = Wᵀ [in, out] for the forward (read transposed from W's [out, in]), W [out, in] for dX.
  const int64_t k = transpose ? in : out, n = transpose ? out : in;
  if (packing.version != w._version() || packing.storage != w.data_ptr() || packing.kernel != kernel) {
    if (kernel == Bf16Kernel::kAmx) {
      AmxPackB(w.data_ptr<float>(), transpose, in, k, n, packing.amx);
    } else {
      Avx512Bf16PackB(w.data_ptr<float>(), transpose, in, k, n, packing.avx512);
    }
    packing.version = w._version();
    packing.storage = w.data_ptr();
    packing.kernel = kernel;
  }
  const float* bias = transpose ? layer_.bias.data_ptr<float>() : nullptr;
  ForBands(rows, ProductFlops(rows, k, n), [&](int64_t r0, int64_t count) {
    if (kernel == Bf16Kernel::kAmx) {
      AmxBf16GemmPacked(a + r0 * k, k, count, packing.amx, bias, c + r0 * n);
    } else {
      Avx512Bf16GemmPacked(a + r0 * k, k, count, packing.avx512, bias, c + r0 * n);
    }
  });
}

void PackedLinear::Multiply(Packing& packing, bool transpose, const float* a, int64_t rows, float* c) {
  const int64_t n = transpose ? layer_.out : layer_.in;
  // BF16: AMX takes any width; vdpbf16ps's 32-column panels leave a narrower layer on FP32.
  if (ActivePlanningProducts() == Products::kBf16 && rows > 0) {
    const Bf16Kernel bf16 = ActiveBf16Kernel();
    if (bf16 == Bf16Kernel::kAmx || Avx512Bf16Supports(n)) {
      MultiplyBf16(transpose ? bf16_forward_ : bf16_backward_, bf16, transpose, a, rows, c);
      return;
    }
  }
  PackedKernel kernel = LoadKernel();
  // AVX-512 panels are 32 wide; a width that is only a multiple of 16 takes the AVX2 kernel.
  if (kernel == PackedKernel::kAvx512 && n % kAvx512Panel != 0) kernel = PackedKernel::kAvx2;
  if (kernel == PackedKernel::kBlas || n % kAvx2Panel != 0) {
    if (transpose) {
      LinearForward(a, rows, layer_, c);
    } else {
      LinearBackwardInput(a, rows, layer_, c);
    }
    return;
  }
  Refresh(packing, transpose, PanelWidth(kernel));
  const int64_t k = transpose ? layer_.in : layer_.out;
  const float* bias = transpose ? layer_.bias.data_ptr<float>() : nullptr;
  // Bands of rows on the intra-op threads (the panels were packed above, before any thread reads them).
  ForBands(rows, ProductFlops(rows, k, n), [&](int64_t r0, int64_t count) {
    if (kernel == PackedKernel::kAvx512) {
      PackedGemmAvx512(a + r0 * k, count, k, packing.panels.data(), n, bias, c + r0 * n);
    } else {
      PackedGemmAvx2(a + r0 * k, count, k, packing.panels.data(), n, bias, c + r0 * n);
    }
  });
}

bool MatmulForTrainingSupported(int64_t n) {
  return LoadKernel() == PackedKernel::kAvx512 && n % kAvx512Panel == 0;
}

namespace {
std::atomic<int> g_training_products{static_cast<int>(Products::kFp32)};
std::atomic<int> g_planning_products{static_cast<int>(Products::kFp32)};

// The best BF16 kernel this CPU runs, or the one RSD_BF16_KERNEL=amx|avx512bf16 names (to compare
// the two on a Xeon that has both).
Bf16Kernel DetectBf16Kernel() {
  const char* env = std::getenv("RSD_BF16_KERNEL");
  if (env != nullptr && *env != '\0') {
    const std::string name(env);
    for (const Bf16Kernel k : {Bf16Kernel::kAmx, Bf16Kernel::kAvx512Bf16}) {
      if (name != Bf16KernelName(k)) continue;
      RSD_CHECK(Bf16KernelSupported(k), "RSD_BF16_KERNEL={}: this CPU cannot run it; unset RSD_BF16_KERNEL", name);
      return k;
    }
    RSD_FAIL("RSD_BF16_KERNEL='{}' is unknown; use amx or avx512bf16 (or unset it)", name);
  }
  if (AmxBf16Available()) return Bf16Kernel::kAmx;
  if (Avx512Bf16Available()) return Bf16Kernel::kAvx512Bf16;
  return Bf16Kernel::kNone;
}
// The BF16 kernel in use; kUnset until the first call resolves it from the CPU.
std::atomic<int> g_bf16_kernel{kUnset};
}  // namespace

Bf16Kernel ActiveBf16Kernel() { return ResolveOnce<Bf16Kernel>(g_bf16_kernel, DetectBf16Kernel); }

bool Bf16KernelSupported(Bf16Kernel kernel) {
  switch (kernel) {
    case Bf16Kernel::kNone: return true;
    case Bf16Kernel::kAmx: return AmxBf16Available();
    case Bf16Kernel::kAvx512Bf16: return Avx512Bf16Available();
  }
  return false;
}

void SetBf16Kernel(Bf16Kernel kernel) {
  RSD_CHECK(Bf16KernelSupported(kernel), "this CPU cannot run the {} BF16 kernel", Bf16KernelName(kernel));
  g_bf16_kernel.store(static_cast<int>(kernel));
}

const char* Bf16KernelName(Bf16Kernel kernel) {
  switch (kernel) {
    case Bf16Kernel::kNone: return "none";
    case Bf16Kernel::kAmx: return "amx";
    case Bf16Kernel::kAvx512Bf16: return "avx512bf16";
  }
  return "?";
}

namespace {
// Stores `products` into a process-wide switch; BF16 needs a BF16 kernel (`key` names the setting).
void StoreProducts(std::atomic<int>& target, Products products, const char* key) {
  RSD_CHECK(products != Products::kBf16 || ActiveBf16Kernel() != Bf16Kernel::kNone,
            "{} = \"bf16\" needs a CPU with AMX-BF16 (Intel Sapphire Rapids or later, the OS granting its tile "
            "state) or AVX512-BF16 (e.g. AMD Zen 4 and later); this machine has neither: use \"fp32\"", key);
  target.store(static_cast<int>(products));
}
}  // namespace

void SetTrainingProducts(Products products) { StoreProducts(g_training_products, products, "train.products"); }
Products ActiveTrainingProducts() { return static_cast<Products>(g_training_products.load()); }
void SetPlanningProducts(Products products) { StoreProducts(g_planning_products, products, "plan.products"); }
Products ActivePlanningProducts() { return static_cast<Products>(g_planning_products.load()); }

const char* ProductsName(Products products) {
  return products == Products::kBf16 ? "bf16" : "fp32";
}

Products ParseProducts(const std::string& name, const std::string& key) {
  if (name == "fp32") return Products::kFp32;
  if (name == "bf16") return Products::kBf16;
  RSD_FAIL("{} '{}' is unknown; use \"fp32\" or \"bf16\" (BF16 products on CPUs with AMX-BF16 or AVX512-BF16)",
           key, name);
}

void MatmulForTraining(const float* a, bool a_trans, int64_t lda, const float* b, bool b_trans, int64_t ldb,
                       int64_t m, int64_t k, int64_t n, const float* bias, float* c) {
  RSD_CHECK(MatmulForTrainingSupported(n), "the packed training product needs AVX-512 and n % 32 == 0 (n = {})", n);
  if (ActiveTrainingProducts() == Products::kBf16) {
    if (ActiveBf16Kernel() == Bf16Kernel::kAmx) {
      AmxBf16Gemm(a, a_trans, lda, b, b_trans, ldb, m, k, n, bias, c);
    } else {
      Avx512Bf16Gemm(a, a_trans, lda, b, b_trans, ldb, m, k, n, bias, c);
    }
    return;
  }
  // Bands of C on the intra-op threads (ForBands): of rows when C is taller than wide, else of
  // 32-column panels, so that each thread packs only its part of B (the weight gradient's C is
  // [out, in] and its B the whole batch).
  const bool by_rows = m >= n;
  ForBands(by_rows ? m : n / kAvx512Panel, ProductFlops(m, k, n), [&](int64_t first, int64_t count) {
    thread_local std::vector<float> scratch;
    const float* a_part = a;
    const float* b_part = b;
    const float* bias_part = bias;
    float* c_part = c;
    int64_t m_part = m, n_part = n;
    if (by_rows) {
      a_part = a_trans ? a + first : a + first * lda;
      c_part = c + first * n;
      m_part = count;
    } else {
      const int64_t j0 = first * kAvx512Panel;
      b_part = b_trans ? b + j0 * ldb : b + j0;
      if (bias != nullptr) bias_part = bias + j0;
      c_part = c + j0;
      n_part = count * kAvx512Panel;
    }
    if (a_trans) {
      BlockedGemmAvx512<true>(a_part, lda, b_part, b_trans, ldb, m_part, k, n_part, bias_part, c_part, n, scratch);
    } else {
      BlockedGemmAvx512<false>(a_part, lda, b_part, b_trans, ldb, m_part, k, n_part, bias_part, c_part, n, scratch);
    }
  });
}

void PackedLinear::Forward(const float* x, int64_t rows, float* y) { Multiply(forward_, true, x, rows, y); }

void PackedLinear::BackwardInput(const float* dy, int64_t rows, float* dx) {
  Multiply(backward_, false, dy, rows, dx);
}

}  // namespace rsd::nn
