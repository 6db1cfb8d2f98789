// The accumulator block that rsd's AVX-512 row tiles share: R ≤ 11 rows × 32 columns of C in 22
// named registers c00, c01 … c100, c101 (row r, 16-column half h: c<r><h>), started from the bias
// (or zero), optionally from C itself, and stored back. The FP32 tile (packed_linear.cc) and the
// BF16-pair tile (avx512_bf16.cc) differ only in their k loop.
//
// Why macros: the accumulators are named variables rather than an array — GCC keeps an array of
// vectors in memory and stores all of it on every k step (packed_linear.cc measured that halving
// the AVX2 kernel's rate) — and a fixed set of names needs the preprocessor to be written once.
//
//   template <int R> __attribute__((target("avx512f"))) void Tile(…, const float* bias, float* c,
//                                                                  int64_t ldc, bool load_c) {
//     RSD_AVX512_TILE_BEGIN          // needs R, bias, c, ldc and load_c in scope
//     for (…) { RSD_AVX512_TILE_ROWS(MY_ROW_UPDATE) }
//     RSD_AVX512_TILE_END
//   }
#pragma once

#include <immintrin.h>

#define RSD_AVX512_TILE_ROWS(M) M(0) M(1) M(2) M(3) M(4) M(5) M(6) M(7) M(8) M(9) M(10)

#define RSD_AVX512_TILE_DECLARE(r) [[maybe_unused]] __m512 c##r##0 = rsd_tile_init0, c##r##1 = rsd_tile_init1;
#define RSD_AVX512_TILE_LOAD(r)                    \
  if constexpr (R > (r)) {                         \
    c##r##0 = _mm512_loadu_ps(c + (r) * ldc);      \
    c##r##1 = _mm512_loadu_ps(c + (r) * ldc + 16); \
  }
#define RSD_AVX512_TILE_STORE(r)                   \
  if constexpr (R > (r)) {                         \
    _mm512_storeu_ps(c + (r) * ldc, c##r##0);      \
    _mm512_storeu_ps(c + (r) * ldc + 16, c##r##1); \
  }

#define RSD_AVX512_TILE_BEGIN                                                                         \
  const __m512 rsd_tile_init0 = bias != nullptr ? _mm512_loadu_ps(bias) : _mm512_setzero_ps();      \
  const __m512 rsd_tile_init1 = bias != nullptr ? _mm512_loadu_ps(bias + 16) : _mm512_setzero_ps(); \
  RSD_AVX512_TILE_ROWS(RSD_AVX512_TILE_DECLARE)                                                      \
  if (load_c) {                                                                                      \
    RSD_AVX512_TILE_ROWS(RSD_AVX512_TILE_LOAD)                                                       \
  }

#define RSD_AVX512_TILE_END RSD_AVX512_TILE_ROWS(RSD_AVX512_TILE_STORE)
