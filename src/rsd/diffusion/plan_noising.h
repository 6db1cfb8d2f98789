// Forward noising of plans with frame 0 held at the clean state s_t (inpainting), and the masked
// ε-prediction loss (paper eq. 3, L_plan). The planner and the critic noise plans the same way.
//
//   rsd::diffusion::NoisedPlans n = rsd::diffusion::NoisePlans(schedule, plan, generator);
//   at::Tensor loss = rsd::diffusion::MaskedEpsilonLoss(model(n.x_t, n.t), n.noise);
#pragma once

#include <ATen/core/Generator.h>
#include <ATen/core/Tensor.h>

#include "rsd/core/row_slice.h"
#include "rsd/diffusion/noise_schedule.h"

namespace rsd::diffusion {

struct NoisedPlans {
  at::Tensor x_t;    // [B, H+1, D]: α(t)x_0 + σ(t)ε on frames 1..H, frame 0 = clean s_t
  at::Tensor noise;  // [B, H+1, D]: ε (frame 0 zero)
  at::Tensor t;      // [B] float32 diffusion times ~ U(t_min, 1)
};

// Draws t ~ U(t_min, 1) and ε ~ N(0, I) from `generator`. With a RowSlice, `plan` is rows
// [first, first + B) of a global batch: t and ε are drawn for all its rows and these are kept, so a
// batch split between processes sees the noise the unsplit batch would. time_power p warps the
// times, t = t_min + (1 − t_min)·u^p (u the uniform draw): p = 1 is the uniform law, bit for bit.
NoisedPlans NoisePlans(const NoiseSchedule& schedule, const at::Tensor& plan, at::Generator& generator,
                       const core::RowSlice& rows = {}, double time_power = 1.0);

// x_t = α(t)·plan + σ(t)·noise with frame 0 held at the plan's clean state: the forward process at
// given times t [B] and noise [B, H+1, D] (NoisePlans draws both; `rsd plan --noise-time` fixes t).
at::Tensor NoiseTo(const NoiseSchedule& schedule, const at::Tensor& plan, const at::Tensor& t, const at::Tensor& noise);

// Replaces frame 0 of x [B, H+1, D] with `state` [B, D] (returns a new tensor).
at::Tensor Inpaint(const at::Tensor& x, const at::Tensor& state);

// mean over batch of (optional weight_b ×) mean over frames 1..H and dims of (ε̂ − ε)²;
// frame 0 (the condition) is left out. weights: [B] or undefined.
at::Tensor MaskedEpsilonLoss(const at::Tensor& predicted, const at::Tensor& noise,
                             const at::Tensor& weights = at::Tensor());

}  // namespace rsd::diffusion
