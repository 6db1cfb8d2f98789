// The quantile toolkit of the distributional baselines (CODAC, O-RAAC, UDAC; BASELINES.md §1, §6):
// quantile fractions τ, the quantile Huber loss over predicted × target quantiles, and the risk
// weights an actor puts on each fraction.
//
//   Fractions f = IqnFractions(batch, 32, generator);          // CODAC's random fractions
//   at::Tensor z = critic->forward(s, a, f.tau);               // [B, N]
//   at::Tensor loss = QuantileHuberLoss(z, f.tau, y, f_next.weight, 1.0);  // y [B, M]
#pragma once

#include <ATen/core/Generator.h>
#include <ATen/core/Tensor.h>

#include <string>

#include "rsd/core/row_slice.h"

namespace rsd::agents::offline {

// How the loss reduces over the predicted quantiles i: CODAC and O-RAAC average (the default);
// the IQN paper, SB3's TQC and RAMAC sum, which is N times larger and interacts with the lr.
enum class QuantileReduction { kMeanOverPredicted, kSumOverPredicted };

// ρ_τ(u) = |τ_i − 1{u < 0}| · L_κ(u) / κ with u_{b,i,j} = target_{b,j} − predicted_{b,i},
// L_κ(u) = ½u² for |u| ≤ κ, κ(|u| − ½κ) beyond (eq. 7–8 of the RS-Diffuser paper; IQN).
// Shapes: predicted [B, N], tau [B, N] or [N] (τ belongs to the *predicted* quantile),
// target [B, M] (detached by the caller), target_weight [B, M] summing to 1 over j (CODAC's p'_j)
// or undefined for the plain mean over j. Returns the mean over the batch of
// Σ_j w_j · reduce_i ρ. Shapes that do not fit are an rsd::Error naming them.
at::Tensor QuantileHuberLoss(const at::Tensor& predicted, const at::Tensor& tau, const at::Tensor& target,
                             const at::Tensor& target_weight, double kappa,
                             QuantileReduction reduction = QuantileReduction::kMeanOverPredicted);

// Quantile fractions per sample: tau [B, N] (ascending) and each fraction's probability mass
// weight [B, N] (rows sum to 1).
struct Fractions {
  at::Tensor tau, weight;
};
// CODAC's `iqn` fractions (distributional/codac.py get_tau): p_i = (u_i + 0.1) / Σ(u + 0.1),
// u ~ U(0, 1) per sample; τ_i = Σ_{k≤i} p_k; the quantiles are read at the midpoints
// τ̂_i = (τ_{i−1} + τ_i) / 2, each with mass p_i.
// `rows`: where the batch sits in a global batch (the draws cover all of it; nn/row_draws.h).
Fractions IqnFractions(int64_t batch, int64_t n, at::Generator& generator, const core::RowSlice& rows = {});
// O-RAAC's fractions (ORAAC.py:162-166): N draws of U(0, upper], one vector shared by every sample
// of the batch: [B, N], unsorted, equal mass. upper = α gives a Monte Carlo CVaR_α sample.
at::Tensor SharedUniformFractions(int64_t batch, int64_t n, double upper, at::Generator& generator);
// Fixed midpoints (2i − 1) / 2N, each with mass 1/N (the QR-head CPU variant and RS-Diffuser's critic).
Fractions MidpointFractions(int64_t batch, int64_t n);

// The weight an actor puts on the quantile at fraction τ (CODAC's distortion derivative,
// distributional/risks.py): "cvar" → 1{τ < α}/α, clamped to `clamp` (the reference clamps at 5,
// so for α = 0.1 it maximises ½·CVaR); "neutral" → 1. Multiply by the fraction's mass and sum.
at::Tensor DistortionWeights(const at::Tensor& tau, const std::string& kind, double alpha, double clamp);

}  // namespace rsd::agents::offline
