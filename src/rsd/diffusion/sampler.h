// Samplers that turn noise into plans: DDIM (η configurable, deterministic at η = 0) and DDPM
// (ancestral), with any number of steps, a temperature on the initial noise, and a Guide applied
// at every step. Frame 0 is the condition: it is set to the clean s_t before every denoiser call
// and in the result, so it equals s_t exactly.
//
// Guidance. DDIM uses the score form ε̂ = ε_θ(x, t) − w·σ(t)·g, equivalent to eq. 2's μ + wΣg up to
// the step's scale; DDPM applies eq. 2 literally: x_s ~ N(μ_θ + w·Σ·g, Σ).
//
//   rsd::diffusion::SamplerOptions options;              // ddim, 20 steps
//   at::Tensor plans = rsd::diffusion::SamplePlans(schedule, denoiser, state, 33, options, &guide, gen);
#pragma once

#include <ATen/core/Generator.h>
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <functional>
#include <string>

#include "rsd/diffusion/noise_schedule.h"

namespace rsd::diffusion {

// ε_θ(x_t, t): x [B, T, D], t [B] → ε̂ [B, T, D].
using Denoiser = std::function<at::Tensor(const at::Tensor& x, const at::Tensor& t)>;
// v [B, T, D] → vᵀ·∂ε̂/∂x at the denoiser's most recent call: [B, T, D].
using DenoiserVjp = std::function<at::Tensor(const at::Tensor& v)>;

// Supplies g = ∇_x ρ(x_t, t) at each sampling step (frame 0's entry must be zero).
class Guide {
 public:
  virtual ~Guide() = default;
  // x [B, T, D], t [B] → g [B, T, D].
  virtual at::Tensor Gradient(const at::Tensor& x, const at::Tensor& t) = 0;
  // True when the guide scores the denoiser's clean estimate x̂_0 = (x_t − σ_t ε̂)/α_t (frame 0
  // reset to the condition) instead of x_t: the sampler passes x̂_0 to Gradient and carries the
  // result back to x_t through x̂_0's Jacobian, ∇_{x_t} ρ = (g0 − σ_t·g0ᵀ∂ε̂/∂x_t)/α_t with the
  // denoiser's vector–Jacobian product (DenoiserVjp; "universal guidance", Bansal et al. 2023).
  // Both cheaper stand-ins for that Jacobian fail (session 7, docs/results/pointmass_cpu.md):
  // I/α_t (ε̂ held fixed) explodes at the first steps; α_t I (unit-Gaussian data) vanishes there,
  // just where the plan's coarse shape is chosen, and lost the branch test's safe branch.
  virtual bool ReadsCleanEstimate() const { return false; }
};

struct SamplerOptions {
  std::string kind = "ddim";  // ddim | ddpm
  int steps = 20;
  double eta = 0.0;           // DDIM stochasticity: 0 deterministic, 1 ≈ DDPM
  double temperature = 1.0;   // scale of the initial noise x_1 ~ N(0, temperature² I)
  double guide_scale = 0.0;   // w
  double clip_x0 = 0.0;       // if > 0, clamp x̂_0 to [−clip, clip] (normalized units)
};

struct SamplerCounts {
  int64_t denoiser_calls = 0;
  int64_t guide_calls = 0;
};

// Samples plans [B, frames, D] conditioned on state [B, D]. A guide that ReadsCleanEstimate needs
// `denoiser_vjp` (the Jacobian of the denoiser's most recent call).
at::Tensor SamplePlans(const NoiseSchedule& schedule, const Denoiser& denoiser,
                       const at::Tensor& state, int64_t frames, const SamplerOptions& options,
                       Guide* guide, at::Generator& generator, SamplerCounts* counts = nullptr,
                       const DenoiserVjp* denoiser_vjp = nullptr);

}  // namespace rsd::diffusion
