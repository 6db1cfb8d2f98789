#include "rsd/diffusion/sampler.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>

#include "rsd/core/error.h"
#include "rsd/diffusion/plan_noising.h"

namespace rsd::diffusion {
namespace {

// Each plan's gradient RMS over frames 1…H (frame 0, the condition, carries none), and with
// `normalize` each plan's gradient divided by it in place. A plain loop: at one plan per decision
// the tensor ops' dispatch would cost more than the arithmetic. Returns the mean RMS over plans.
double PlanRms(at::Tensor& grad, bool normalize) {
  if (grad.scalar_type() != torch::kFloat32 || !grad.is_contiguous()) grad = grad.to(torch::kFloat32).contiguous();
  const int64_t b = grad.size(0), per_plan = grad.size(1) * grad.size(2);
  const int64_t entries = std::max<int64_t>((grad.size(1) - 1) * grad.size(2), 1);
  float* g = grad.data_ptr<float>();
  double total = 0.0;
  for (int64_t p = 0; p < b; ++p) {
    float* row = g + p * per_plan;
    double squares = 0.0;
    for (int64_t i = 0; i < per_plan; ++i) squares += static_cast<double>(row[i]) * row[i];
    const double rms = std::sqrt(squares / static_cast<double>(entries));
    total += rms;
    // A plan whose gradient vanishes keeps a zero step rather than a division by zero.
    if (normalize && rms > 0.0) {
      const float inverse = static_cast<float>(1.0 / rms);
      for (int64_t i = 0; i < per_plan; ++i) row[i] *= inverse;
    }
  }
  return b > 0 ? total / static_cast<double>(b) : 0.0;
}

}  // namespace

void CheckSamplerOptions(const SamplerOptions& options) {
  RSD_CHECK(options.kind == "ddim" || options.kind == "ddpm",
            "sampler '{}' is unknown; use ddim or ddpm", options.kind);
  RSD_CHECK(options.eta >= 0.0 && options.eta <= 1.0, "DDIM eta must lie in [0, 1], got {}", options.eta);
  RSD_CHECK(options.temperature > 0.0, "sampling temperature must be positive, got {}",
            options.temperature);
  RSD_CHECK(options.guide_norm == "none" || options.guide_norm == "rms",
            "plan.guide_norm '{}' is unknown; use none (the paper's gradient) or rms (each plan's gradient "
            "divided by its root mean square)",
            options.guide_norm);
}

at::Tensor SamplePlans(const NoiseSchedule& schedule, const Denoiser& denoiser,
                       const at::Tensor& state, int64_t frames, const SamplerOptions& options,
                       Guide* guide, at::Generator& generator, SamplerCounts* counts,
                       const DenoiserVjp* denoiser_vjp) {
  CheckSamplerOptions(options);
  const int64_t b = state.size(0), d = state.size(1);
  const bool guided = guide != nullptr && options.guide_scale != 0.0;
  const bool on_clean_estimate = guided && guide->ReadsCleanEstimate();
  RSD_CHECK(!on_clean_estimate || denoiser_vjp != nullptr,
            "guidance on the clean estimate x̂_0 needs the denoiser's vector-Jacobian product");
  const std::vector<double> times = schedule.SamplingTimes(options.steps);

  at::Tensor x = torch::randn({b, frames, d}, generator, torch::kFloat32) * options.temperature;
  x = Inpaint(x, state);
  for (int i = 0; i < options.steps; ++i) {
    const double t = times[i], s = times[i + 1];
    const double alpha_t = schedule.Alpha(t), sigma_t = schedule.Sigma(t);
    const double alpha_s = schedule.Alpha(s), sigma_s = schedule.Sigma(s);
    const at::Tensor t_batch = torch::full({b}, t, torch::kFloat32);

    at::Tensor eps;
    {
      torch::NoGradGuard no_grad;
      eps = denoiser(x, t_batch);
    }
    if (counts != nullptr) ++counts->denoiser_calls;
    at::Tensor grad;
    if (on_clean_estimate) {
      at::Tensor x0 = (x - sigma_t * eps) / alpha_t;
      x0.select(1, 0).copy_(x.select(1, 0));  // the condition s_t, as inpainted into x
      const at::Tensor g0 = guide->Gradient(x0, t_batch).detach();  // frame 0 zero
      // ∂x̂_0/∂x_t = (I − σ_t·∂ε̂/∂x_t)/α_t, applied to g0 from the left.
      grad = (g0 - sigma_t * (*denoiser_vjp)(g0)) / alpha_t;
      grad.select(1, 0).zero_();
      if (counts != nullptr) ++counts->guide_calls;
    } else if (guided) {
      grad = guide->Gradient(x, t_batch).detach();
      if (counts != nullptr) ++counts->guide_calls;
    }
    if (guided) {
      const double rms = PlanRms(grad, options.guide_norm == "rms");
      if (counts != nullptr) {
        if (counts->guide_rms_by_step.size() < static_cast<size_t>(options.steps)) counts->guide_rms_by_step.resize(options.steps);
        counts->guide_rms_by_step[i] += rms;
      }
    }

    torch::NoGradGuard no_grad;
    if (options.kind == "ddim") {
      if (guided) eps = eps - options.guide_scale * sigma_t * grad;  // score-form guidance
      at::Tensor x0 = (x - sigma_t * eps) / alpha_t;
      if (options.clip_x0 > 0) x0 = x0.clamp(-options.clip_x0, options.clip_x0);
      // DDIM (Song et al., eq. 12): σ_η² = η²·(σ_s²/σ_t²)·(1 − ᾱ_t/ᾱ_s).
      const double ratio = (alpha_t * alpha_t) / (alpha_s * alpha_s);
      const double noise_var = options.eta * options.eta * (sigma_s * sigma_s) / (sigma_t * sigma_t) * (1 - ratio);
      const double direction = std::sqrt(std::max(0.0, sigma_s * sigma_s - noise_var));
      x = alpha_s * x0 + direction * eps;
      if (noise_var > 0 && i + 1 < options.steps) {
        x = x + std::sqrt(noise_var) * torch::randn(x.sizes(), generator, torch::kFloat32);
      }
    } else {
      // DDPM posterior q(x_s | x_t, x̂_0) written with ε̂: μ = (x − (β/σ_t)·ε̂)/α_{t|s},
      // Σ = β·σ_s²/σ_t² with α_{t|s} = α_t/α_s and β = 1 − α_{t|s}².
      const double alpha_ts = alpha_t / alpha_s;
      const double beta = 1.0 - alpha_ts * alpha_ts;
      at::Tensor mean;
      if (options.clip_x0 > 0) {
        const at::Tensor x0 = ((x - sigma_t * eps) / alpha_t).clamp(-options.clip_x0, options.clip_x0);
        // Same posterior mean written with x̂_0.
        mean = (alpha_s * beta / (sigma_t * sigma_t)) * x0 +
               (alpha_ts * sigma_s * sigma_s / (sigma_t * sigma_t)) * x;
      } else {
        mean = (x - (beta / sigma_t) * eps) / alpha_ts;
      }
      const double variance = beta * (sigma_s * sigma_s) / (sigma_t * sigma_t);
      if (guided) mean = mean + options.guide_scale * variance * grad;  // eq. 2: μ + wΣg
      x = mean;
      if (i + 1 < options.steps) {
        x = x + std::sqrt(variance) * torch::randn(x.sizes(), generator, torch::kFloat32);
      }
    }
    x = Inpaint(x, state);
  }
  return x;
}

}  // namespace rsd::diffusion
