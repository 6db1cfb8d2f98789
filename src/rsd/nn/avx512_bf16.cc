#include "rsd/nn/avx512_bf16.h"

#include <immintrin.h>

#include <algorithm>
#include <utility>

#include "rsd/core/error.h"
#include "rsd/nn/avx512_tile.h"
#include "rsd/nn/parallel_bands.h"

namespace rsd::nn {
namespace {

// 32-column panels, 11-row tiles: 22 accumulators + 2 panel loads + 1 broadcast ≤ 32 registers,
// and a plan's 33 frames are three tiles — the FP32 AVX-512 kernel's shape (packed_linear.cc).
constexpr int64_t kPanel = 32;
constexpr int kTileRows = 11;
// Rows rounded and multiplied together: that part of A stays in cache while every panel passes.
constexpr int64_t kChunkRows = 66;

int64_t Pairs(int64_t k) { return (k + 1) / 2; }

// Lane masks for the `left` (≤ 32) elements of a step: the first 16 and the next 16 floats.
struct StepMasks {
  __mmask16 low, high;
};
inline StepMasks MasksFor(int64_t left) {
  return {static_cast<__mmask16>((1U << std::min<int64_t>(16, left)) - 1U),
          static_cast<__mmask16>(left > 16 ? (1U << (left - 16)) - 1U : 0U)};
}

// Up to 32 floats at src → 32 BF16 values in order (round to nearest even, vcvtne2ps2bf16), the
// lanes the masks leave out zero. Every element, full step or tail, is rounded by this one
// instruction, so its value never depends on its position.
__attribute__((target("avx512f,avx512bf16"))) inline __m512i Round32(const float* src, StepMasks m) {
  return reinterpret_cast<__m512i>(
      _mm512_cvtne2ps_pbh(_mm512_maskz_loadu_ps(m.high, src + 16), _mm512_maskz_loadu_ps(m.low, src)));
}

// n floats → n BF16 values.
__attribute__((target("avx512f,avx512bw,avx512bf16"))) void RoundRow(const float* src, int64_t n, uint16_t* dst) {
  for (int64_t j = 0; j < n; j += 32) {
    const int64_t left = std::min<int64_t>(32, n - j);
    const auto lanes = static_cast<__mmask32>((1ULL << left) - 1ULL);
    _mm512_mask_storeu_epi16(dst + j, lanes, Round32(src + j, MasksFor(left)));
  }
}

// A[rows, k] (stride lda) → BF16 pairs [rows][⌈k/2⌉]: a row's BF16 values in order *are* its
// pairs (little-endian: element 2p in the low half), so each row is rounded straight into place;
// an odd k's last high half is zeroed.
void RoundRowsToPairs(const float* a, int64_t lda, int64_t rows, int64_t k, uint32_t* out) {
  const int64_t pairs = Pairs(k);
  for (int64_t r = 0; r < rows; ++r) {
    uint32_t* dst = out + r * pairs;
    dst[pairs - 1] = 0;
    RoundRow(a + r * lda, k, reinterpret_cast<uint16_t*>(dst));
  }
}

// permutex2var indices that interleave two vectors of 32 BF16 values into pairs: element i of the
// first operand, or 32 + i of the second; pairs 0–15, then 16–31.
alignas(64) constexpr int16_t kInterleaveLow[32] = {0, 32, 1, 33, 2, 34, 3, 35, 4, 36, 5, 37, 6, 38, 7, 39,
                                                    8, 40, 9, 41, 10, 42, 11, 43, 12, 44, 13, 45, 14, 46, 15, 47};
alignas(64) constexpr int16_t kInterleaveHigh[32] = {16, 48, 17, 49, 18, 50, 19, 51, 20, 52, 21, 53, 22, 54, 23, 55,
                                                     24, 56, 25, 57, 26, 58, 27, 59, 28, 60, 29, 61, 30, 62, 31, 63};

// Two rows of n floats → n BF16 pairs, out[j] = (lo[j] low half, hi[j] high half), rounded by the
// same instruction as RoundRow; hi == nullptr gives zero high halves (an odd k's last pair). This
// is one pair row of B's panels, or of the weight gradient's transposed A.
__attribute__((target("avx512f,avx512bw,avx512bf16"))) void InterleaveRows(const float* lo, const float* hi, int64_t n,
                                                                           uint32_t* out) {
  const __m512i first = _mm512_load_si512(kInterleaveLow), second = _mm512_load_si512(kInterleaveHigh);
  for (int64_t j = 0; j < n; j += 32) {
    const StepMasks m = MasksFor(std::min<int64_t>(32, n - j));
    const __m512i low = Round32(lo + j, m);
    const __m512i high = hi != nullptr ? Round32(hi + j, m) : _mm512_setzero_si512();
    _mm512_mask_storeu_epi32(out + j, m.low, _mm512_permutex2var_epi16(low, first, high));
    _mm512_mask_storeu_epi32(out + j + 16, m.high, _mm512_permutex2var_epi16(low, second, high));
  }
}

// C[R, 32] = A[R, pairs]·panel[pairs, 32] (+ bias[32]), or C += … with load_c; each step adds two
// k terms. A's pair (r, p) is a[r·lda + p], or a[p·lda + r] with kATransposed (the weight
// gradient's dYᵀ, packed pair-major).
template <int R, bool kATransposed = false>
__attribute__((target("avx512f,avx512bf16"))) inline void Tile(const uint32_t* a, int64_t lda, const uint32_t* panel,
                                                              int64_t pairs, const float* bias, float* c,
                                                              int64_t ldc, bool load_c = false) {
  static_assert(R >= 1 && R <= kTileRows);
  RSD_AVX512_TILE_BEGIN
  for (int64_t p = 0; p < pairs; ++p) {
    const auto b0 = reinterpret_cast<__m512bh>(_mm512_loadu_si512(panel + p * kPanel));
    const auto b1 = reinterpret_cast<__m512bh>(_mm512_loadu_si512(panel + p * kPanel + 16));
#define RSD_ROW(r)                                                                                  \
  if constexpr (R > (r)) {                                                                          \
    const uint32_t pair = kATransposed ? a[p * lda + (r)] : a[(r) * lda + p];                      \
    const auto av = reinterpret_cast<__m512bh>(_mm512_set1_epi32(static_cast<int>(pair)));         \
    c##r##0 = _mm512_dpbf16_ps(c##r##0, av, b0);                                                    \
    c##r##1 = _mm512_dpbf16_ps(c##r##1, av, b1);                                                    \
  }
    RSD_AVX512_TILE_ROWS(RSD_ROW)
#undef RSD_ROW
  }
  RSD_AVX512_TILE_END
}

// The last rows of a chunk (fewer than a tile): the row count must be a constant, so dispatch.
template <bool kATransposed, int... I>
__attribute__((target("avx512f,avx512bf16"))) void RemainderTile(int rows, std::integer_sequence<int, I...> /*unused*/,
                                                                 const uint32_t* a, int64_t lda,
                                                                 const uint32_t* panel, int64_t pairs,
                                                                 const float* bias, float* c, int64_t ldc,
                                                                 bool load_c = false) {
  ((rows == I + 1 ? Tile<I + 1, kATransposed>(a, lda, panel, pairs, bias, c, ldc, load_c) : void()), ...);
}

// k blocks: 256 pairs of a 32-column panel (32 KB) stay in L1 while every row tile of the chunk
// passes over them; C is stored and reloaded between blocks, which leaves its sums' bits alone.
constexpr int64_t kBlockPairs = 256;

// C[m, n] (row stride n) = A·B (+ bias), A already rounded into pairs: [m][pairs] (pair (r, p) at
// a[r·pairs + p]), or with kATransposed [pairs][m] (at a[p·m + r]).
template <bool kATransposed>
__attribute__((target("avx512f,avx512bf16"))) void MultiplyPairs(const uint32_t* a, int64_t m,
                                                                const Bf16PairPanels& b, const float* bias,
                                                                float* c) {
  const int64_t n = b.n, pairs = Pairs(b.k);
  const int64_t a_stride = kATransposed ? m : pairs;
  for (int64_t kb = 0; kb < pairs; kb += kBlockPairs) {
    const int64_t kc = std::min(kBlockPairs, pairs - kb);
    const bool load_c = kb > 0;
    for (int64_t r0 = 0; r0 < m; r0 += kChunkRows) {
      const int64_t r1 = std::min(m, r0 + kChunkRows);
      for (int64_t q = 0; q < n / kPanel; ++q) {
        const uint32_t* panel = b.pairs.data() + (q * pairs + kb) * kPanel;
        const float* bq = bias != nullptr && !load_c ? bias + q * kPanel : nullptr;
        const auto at = [&](int64_t r) { return kATransposed ? a + kb * m + r : a + r * pairs + kb; };
        int64_t r = r0;
        for (; r + kTileRows <= r1; r += kTileRows) {
          Tile<kTileRows, kATransposed>(at(r), a_stride, panel, kc, bq, c + r * n + q * kPanel, n, load_c);
        }
        RemainderTile<kATransposed>(static_cast<int>(r1 - r), std::make_integer_sequence<int, kTileRows - 1>{},
                                    at(r), a_stride, panel, kc, bq, c + r * n + q * kPanel, n, load_c);
      }
    }
  }
}

}  // namespace

bool Avx512Bf16Available() {
  static const bool available = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                                __builtin_cpu_supports("avx512bf16");
  return available;
}

void Avx512Bf16PackB(const float* b, bool b_trans, int64_t ldb, int64_t k, int64_t n, Bf16PairPanels& packed) {
  RSD_CHECK(k > 0 && n > 0, "Avx512Bf16PackB: empty operand {}×{}", k, n);
  RSD_CHECK(Avx512Bf16Supports(n), "Avx512Bf16PackB: the output width {} is not a multiple of 32", n);
  RSD_CHECK(Avx512Bf16Available(), "BF16 products need a CPU with AVX512-BF16; use FP32 products");
  const int64_t pairs = Pairs(k);
  packed.k = k;
  packed.n = n;
  packed.pairs.resize(static_cast<size_t>(pairs * n));
  // Rows 2q and 2q + 1 of op(B): B's own rows, or gathered from the stored [n, k] array's columns.
  thread_local std::vector<float> gathered;
  if (b_trans) gathered.resize(static_cast<size_t>(2 * n));
  for (int64_t q = 0; q < pairs; ++q) {
    const bool has_high = 2 * q + 1 < k;
    const float* lo = gathered.data();
    if (b_trans) {
      for (int64_t j = 0; j < n; ++j) {
        gathered[j] = b[j * ldb + 2 * q];
        if (has_high) gathered[n + j] = b[j * ldb + 2 * q + 1];
      }
    } else {
      lo = b + 2 * q * ldb;
    }
    const float* hi = !has_high ? nullptr : b_trans ? gathered.data() + n : lo + ldb;
    for (int64_t panel = 0; panel < n / kPanel; ++panel) {
      InterleaveRows(lo + panel * kPanel, hi != nullptr ? hi + panel * kPanel : nullptr, kPanel,
                     packed.pairs.data() + (panel * pairs + q) * kPanel);
    }
  }
}

void Avx512Bf16GemmPacked(const float* a, int64_t lda, int64_t m, const Bf16PairPanels& b, const float* bias,
                          float* c) {
  RSD_CHECK(Avx512Bf16Available(), "BF16 products need a CPU with AVX512-BF16; use FP32 products");
  RSD_CHECK(m > 0 && b.k > 0 && Avx512Bf16Supports(b.n), "Avx512Bf16GemmPacked: bad product {}×{}×{}", m, b.k, b.n);
  const int64_t pairs = Pairs(b.k);
  thread_local std::vector<uint32_t> a_pairs;
  a_pairs.resize(static_cast<size_t>(std::min(m, kChunkRows) * pairs));
  for (int64_t r0 = 0; r0 < m; r0 += kChunkRows) {
    const int64_t rows = std::min(kChunkRows, m - r0);
    RoundRowsToPairs(a + r0 * lda, lda, rows, b.k, a_pairs.data());
    MultiplyPairs<false>(a_pairs.data(), rows, b, bias, c + r0 * b.n);
  }
}

namespace {

// One band of C's rows of the training product, A rounded here: into [m][pairs] from its rows, or
// with a_trans (op(A) = the stored [k, m] array's transpose) into [pairs][m] from two stored rows
// at a time — contiguous reads either way.
void RoundAndMultiply(const float* a, bool a_trans, int64_t lda, int64_t m, const Bf16PairPanels& b,
                      const float* bias, float* c) {
  const int64_t k = b.k, pairs = Pairs(k);
  thread_local std::vector<uint32_t> a_pairs;
  a_pairs.resize(static_cast<size_t>(m * pairs));
  if (a_trans) {
    for (int64_t q = 0; q < pairs; ++q) {
      InterleaveRows(a + 2 * q * lda, 2 * q + 1 < k ? a + (2 * q + 1) * lda : nullptr, m, a_pairs.data() + q * m);
    }
    MultiplyPairs<true>(a_pairs.data(), m, b, bias, c);
  } else {
    RoundRowsToPairs(a, lda, m, k, a_pairs.data());
    MultiplyPairs<false>(a_pairs.data(), m, b, bias, c);
  }
}

}  // namespace

void Avx512Bf16Gemm(const float* a, bool a_trans, int64_t lda, const float* b, bool b_trans, int64_t ldb, int64_t m,
                    int64_t k, int64_t n, const float* bias, float* c) {
  RSD_CHECK(Avx512Bf16Available(), "BF16 products need a CPU with AVX512-BF16; use FP32 products");
  RSD_CHECK(m > 0 && k > 0 && Avx512Bf16Supports(n), "Avx512Bf16Gemm: bad product {}×{}×{}", m, k, n);
  thread_local Bf16PairPanels b_packed;
  Avx512Bf16PackB(b, b_trans, ldb, k, n, b_packed);
  // B is rounded once, here; bands of C's rows then run on the intra-op threads, each reading this
  // thread's packed B through `shared` (inside the lambda `b_packed` would name the worker's own).
  const Bf16PairPanels& shared = b_packed;
  ForBands(m, ProductFlops(m, k, n), [&](int64_t first, int64_t count) {
    RoundAndMultiply(a_trans ? a + first : a + first * lda, a_trans, lda, count, shared, bias, c + first * n);
  });
}

}  // namespace rsd::nn
