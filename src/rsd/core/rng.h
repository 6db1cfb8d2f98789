// Rng and seed derivation: one user seed fans out to every consumer, reproducibly.
//
// rsd's own random numbers (environment resets and penalties, dataset sampling) come from Rng, a
// xoshiro256** generator with hand-written uniform/normal draws, so a seed gives the same stream on
// every compiler and standard library (std::normal_distribution is not portable across them).
// DeriveSeed(seed, stream, index) gives independent child seeds: environment i of a VectorEnv,
// the data sampler, torch.
//
//   rsd::core::Rng rng(rsd::core::DeriveSeed(seed, "env", i));
//   double u = rng.Uniform();      // [0, 1)
//   double z = rng.Normal();       // N(0, 1)
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace rsd::core {

// A child seed of `seed` for the named stream and index; distinct (stream, index) pairs give
// statistically independent seeds (splitmix64 over a hash of the inputs).
uint64_t DeriveSeed(uint64_t seed, std::string_view stream, uint64_t index = 0);

class Rng {
 public:
  explicit Rng(uint64_t seed);

  uint64_t NextU64();
  // Uniform in [0, 1) with 53 random bits.
  double Uniform();
  // Uniform in [low, high).
  double Uniform(double low, double high);
  // Uniform integer in [0, n); n must be positive. Unbiased (rejection sampling).
  uint64_t UniformInt(uint64_t n);
  // Standard normal (Box-Muller). No value is cached between calls, so State() is the whole state.
  double Normal();
  bool Bernoulli(double p) { return Uniform() < p; }

  // The full generator state, for checkpoints that must resume the exact stream.
  std::array<uint64_t, 4> State() const { return s_; }
  void SetState(const std::array<uint64_t, 4>& state) { s_ = state; }

 private:
  std::array<uint64_t, 4> s_{};
};

}  // namespace rsd::core
