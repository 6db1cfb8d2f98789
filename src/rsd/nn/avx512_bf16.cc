#include "rsd/nn/avx512_bf16.h"

#include <immintrin.h>

#include <algorithm>
#include <utility>

#include "rsd/core/error.h"

namespace rsd::nn {
namespace {

// 32-column panels, 11-row tiles: 22 accumulators + 2 panel loads + 1 broadcast ≤ 32 registers,
// and a plan's 33 frames are three tiles — the FP32 AVX-512 kernel's shape (packed_linear.cc).
constexpr int64_t kPanel = 32;
constexpr int kTileRows = 11;
// Rows rounded and multiplied together: that part of A stays in cache while every panel passes.
constexpr int64_t kChunkRows = 66;

int64_t Pairs(int64_t k) { return (k + 1) / 2; }

// n floats → n BF16 values (round to nearest even, vcvtne2ps2bf16), 32 at a time, the tail masked
// so that every element is rounded by the same instruction whatever its position.
__attribute__((target("avx512f,avx512bw,avx512bf16"))) void RoundRow(const float* src, int64_t n, uint16_t* dst) {
  int64_t j = 0;
  for (; j + 32 <= n; j += 32) {
    const __m512bh v = _mm512_cvtne2ps_pbh(_mm512_loadu_ps(src + j + 16), _mm512_loadu_ps(src + j));
    _mm512_storeu_si512(dst + j, reinterpret_cast<__m512i>(v));
  }
  if (j == n) return;
  const int64_t left = n - j;
  const auto low = static_cast<__mmask16>((1U << std::min<int64_t>(16, left)) - 1U);
  const auto high = static_cast<__mmask16>(left > 16 ? (1U << (left - 16)) - 1U : 0U);
  const __m512 lo = _mm512_maskz_loadu_ps(low, src + j);
  const __m512 hi = _mm512_maskz_loadu_ps(high, src + j + 16);
  const __m512bh v = _mm512_cvtne2ps_pbh(hi, lo);
  const auto lanes = static_cast<__mmask32>((1ULL << left) - 1ULL);
  _mm512_mask_storeu_epi16(dst + j, lanes, reinterpret_cast<__m512i>(v));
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

#define RSD_FOR_ROWS(M) M(0) M(1) M(2) M(3) M(4) M(5) M(6) M(7) M(8) M(9) M(10)

// C[R, 32] = A[R, pairs]·panel[pairs, 32] (+ bias[32]); each step adds two k terms.
template <int R>
__attribute__((target("avx512f,avx512bf16"))) inline void Tile(const uint32_t* a, int64_t lda, const uint32_t* panel,
                                                              int64_t pairs, const float* bias, float* c,
                                                              int64_t ldc) {
  static_assert(R >= 1 && R <= kTileRows);
  const __m512 init0 = bias != nullptr ? _mm512_loadu_ps(bias) : _mm512_setzero_ps();
  const __m512 init1 = bias != nullptr ? _mm512_loadu_ps(bias + 16) : _mm512_setzero_ps();
#define RSD_DECLARE(r) [[maybe_unused]] __m512 c##r##0 = init0, c##r##1 = init1;
  RSD_FOR_ROWS(RSD_DECLARE)
#undef RSD_DECLARE
  for (int64_t p = 0; p < pairs; ++p) {
    const auto b0 = reinterpret_cast<__m512bh>(_mm512_loadu_si512(panel + p * kPanel));
    const auto b1 = reinterpret_cast<__m512bh>(_mm512_loadu_si512(panel + p * kPanel + 16));
#define RSD_ROW(r)                                                                                      \
  if constexpr (R > (r)) {                                                                              \
    const auto av = reinterpret_cast<__m512bh>(_mm512_set1_epi32(static_cast<int>(a[(r) * lda + p]))); \
    c##r##0 = _mm512_dpbf16_ps(c##r##0, av, b0);                                                        \
    c##r##1 = _mm512_dpbf16_ps(c##r##1, av, b1);                                                        \
  }
    RSD_FOR_ROWS(RSD_ROW)
#undef RSD_ROW
  }
#define RSD_STORE(r)                               \
  if constexpr (R > (r)) {                         \
    _mm512_storeu_ps(c + (r) * ldc, c##r##0);      \
    _mm512_storeu_ps(c + (r) * ldc + 16, c##r##1); \
  }
  RSD_FOR_ROWS(RSD_STORE)
#undef RSD_STORE
}

#undef RSD_FOR_ROWS

// The last rows of a chunk (fewer than a tile): the row count must be a constant, so dispatch.
template <int... I>
__attribute__((target("avx512f,avx512bf16"))) void RemainderTile(int rows, std::integer_sequence<int, I...> /*unused*/,
                                                                 const uint32_t* a, int64_t lda,
                                                                 const uint32_t* panel, int64_t pairs,
                                                                 const float* bias, float* c, int64_t ldc) {
  ((rows == I + 1 ? Tile<I + 1>(a, lda, panel, pairs, bias, c, ldc) : void()), ...);
}

// C[rows, n] = A·B (+ bias) with A already in pairs [rows][pairs].
__attribute__((target("avx512f,avx512bf16"))) void GemmPairs(const uint32_t* a, int64_t rows,
                                                            const Bf16PairPanels& b, const float* bias, float* c) {
  const int64_t pairs = Pairs(b.k), n = b.n;
  for (int64_t q = 0; q < n / kPanel; ++q) {
    const uint32_t* panel = b.pairs.data() + q * pairs * kPanel;
    const float* bq = bias != nullptr ? bias + q * kPanel : nullptr;
    int64_t r = 0;
    for (; r + kTileRows <= rows; r += kTileRows) {
      Tile<kTileRows>(a + r * pairs, pairs, panel, pairs, bq, c + r * n + q * kPanel, n);
    }
    RemainderTile(static_cast<int>(rows - r), std::make_integer_sequence<int, kTileRows - 1>{}, a + r * pairs,
                  pairs, panel, pairs, bq, c + r * n + q * kPanel, n);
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
  packed.pairs.assign(static_cast<size_t>(pairs * n), 0U);
  // Row p of op(B), rounded by the same instruction as A's rows, then interleaved with row p + 1.
  std::vector<float> row(static_cast<size_t>(n));
  std::vector<uint16_t> rounded(static_cast<size_t>(n));
  for (int64_t p = 0; p < k; ++p) {
    for (int64_t j = 0; j < n; ++j) row[j] = b_trans ? b[j * ldb + p] : b[p * ldb + j];
    RoundRow(row.data(), n, rounded.data());
    const int shift = p % 2 == 0 ? 0 : 16;
    for (int64_t j = 0; j < n; ++j) {
      const int64_t q = j / kPanel, col = j % kPanel;
      packed.pairs[(q * pairs + p / 2) * kPanel + col] |= static_cast<uint32_t>(rounded[j]) << shift;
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
    GemmPairs(a_pairs.data(), rows, b, bias, c + r0 * b.n);
  }
}

}  // namespace rsd::nn
