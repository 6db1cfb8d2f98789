// ExpInRange: a branch-free float exponential that vectorises inside a loop (the GELU and the fused
// attention softmax use it). Accurate to about one float ulp for arguments in [−87, 87]; callers
// clamp to that range.
#pragma once

#include <cstdint>
#include <cstring>

namespace rsd::nn {

// e^v for v in [−87, 87], branch-free so loops over it vectorise: v = n·ln2 + r with |r| ≤ ln2/2,
// e^r by its degree-6 Taylor polynomial (truncation ≤ 1.2e-7 relative, about one float ulp),
// 2^n built in the exponent bits. ln2 is split into a short high part and a correction so n·ln2
// is exact in float.
__attribute__((always_inline)) inline float ExpInRange(float v) {
  constexpr float kLog2e = 1.4426950408889634F;
  constexpr float kLn2High = 0.693145751953125F;
  constexpr float kLn2Low = 1.428606765330187e-06F;
  constexpr float kRound = 12582912.0F;  // 1.5·2^23: adding and subtracting it rounds to nearest
  const float n = (v * kLog2e + kRound) - kRound;
  const float r = (v - n * kLn2High) - n * kLn2Low;
  const float p =
      1.0F + r * (1.0F + r * (0.5F + r * (1.0F / 6 + r * (1.0F / 24 + r * (1.0F / 120 + r * (1.0F / 720))))));
  const int32_t bits = (static_cast<int32_t>(n) + 127) << 23;
  float scale;
  std::memcpy(&scale, &bits, sizeof scale);
  return p * scale;
}


}  // namespace rsd::nn
