// Issue rate of 512-bit FP32 FMA (vfmadd231ps, 32 flops) against the BF16 dot product
// (vdpbf16ps, 64 flops) on this core: 12 independent register accumulators hide the latency.
#include <immintrin.h>
#include <chrono>
#include <cstdio>
#define R12(X) X(0) X(1) X(2) X(3) X(4) X(5) X(6) X(7) X(8) X(9) X(10) X(11)
#define DECL(i) __m512 a##i = _mm512_set1_ps(0.f);
#define FMA(i) a##i = _mm512_fmadd_ps(x, y, a##i); asm volatile("" : "+v"(a##i));
#define DP(i) a##i = _mm512_dpbf16_ps(a##i, bx, by); asm volatile("" : "+v"(a##i));
#define SUM(i) s += _mm512_reduce_add_ps(a##i);
static double Now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
int main(int argc, char**) {
  const long iters = 100000000;
  R12(DECL)
  __m512 x = _mm512_set1_ps(1.0f + argc * 1e-7f), y = _mm512_set1_ps(0.9999f);
  __m512bh bx = (__m512bh)_mm512_set1_epi16(0x3f80 + argc - 1), by = (__m512bh)_mm512_set1_epi16(0x3f80);
  for (int rep = 0; rep < 3; ++rep) {
    double t0 = Now();
    for (long i = 0; i < iters; ++i) { R12(FMA) }
    double t1 = Now();
    for (long i = 0; i < iters; ++i) { R12(DP) }
    double t2 = Now();
    double n = 12.0 * iters;
    std::printf("{\"fma512_per_ns\": %.3f, \"dpbf16_512_per_ns\": %.3f, \"fp32_gflops\": %.1f, \"bf16_gflops\": %.1f}\n",
                n / (t1 - t0) * 1e-9, n / (t2 - t1) * 1e-9, n * 32 / (t1 - t0) * 1e-9, n * 64 / (t2 - t1) * 1e-9);
  }
  float s = 0; R12(SUM) return s == 1234.5f;
}
