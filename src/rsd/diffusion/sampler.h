// Samplers that turn noise into plans: DDIM (η configurable, deterministic at η = 0) and DDPM
// (ancestral), with any number of steps, a temperature on the initial noise, and a Guide applied
// at every step. Frame 0 is the condition: it is set to the clean s_t before every denoiser call
// and in the result, so it equals s_t exactly.
//
// Guidance. DDIM uses the score form ε̂ = ε_θ(x, t) − w·σ(t)·g, equivalent to eq. 2's μ + wΣg up to
// the step's scale; DDPM applies eq. 2 literally: x_s ~ N(μ_θ + w·Σ·g, Σ).
//
// Guidance step (SamplerOptions::guide_norm). "none" (the paper): g as the guide gives it, so one
// w moves plans by as much as the risk measure's gradient is steep — the CVaR_0.1 of a few lower
// quantiles and the mean of all of them differ in size, and one shared w is too large for one of
// them (docs/results/baselines_cpu.md, session 35). "rms": each plan's g divided by its root mean
// square over the plan's entries (frames 1…H), so w is the step's size in ε units for every risk
// and only the gradient's direction depends on the measure (normalised gradient ascent).
//
//   rsd::diffusion::SamplerOptions options;              // ddim, 20 steps
//   at::Tensor plans = rsd::diffusion::SamplePlans(schedule, denoiser, state, 33, options, &guide, gen);
#pragma once

#include <ATen/core/Generator.h>
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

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
  std::string guide_norm = "none";  // none (the paper's g) | rms (g / RMS(g) per plan)
};

// Checks the sampler's settings name known kinds and lie in range; the message names the setting.
void CheckSamplerOptions(const SamplerOptions& options);

struct SamplerCounts {
  int64_t denoiser_calls = 0;
  int64_t guide_calls = 0;
  // Per sampling step i (from the noisiest), Σ over calls of the mean over plans of RMS(g), the
  // guide's raw gradient before any normalisation: how steep the risk measure is where it guides.
  std::vector<double> guide_rms_by_step;
};

// Samples plans [B, frames, D] conditioned on state [B, D]. A guide that ReadsCleanEstimate needs
// `denoiser_vjp` (the Jacobian of the denoiser's most recent call).
at::Tensor SamplePlans(const NoiseSchedule& schedule, const Denoiser& denoiser,
                       const at::Tensor& state, int64_t frames, const SamplerOptions& options,
                       Guide* guide, at::Generator& generator, SamplerCounts* counts = nullptr,
                       const DenoiserVjp* denoiser_vjp = nullptr);

}  // namespace rsd::diffusion
