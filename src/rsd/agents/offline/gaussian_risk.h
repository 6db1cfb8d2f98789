// Risk of a Gaussian return Z ~ N(μ, σ²), as OWCPG's critic models it (BASELINES.md §4):
// the lower-tail CVaR_α(Z) = μ − σ · φ(Φ⁻¹(α)) / α, with φ and Φ the standard normal density and
// distribution. At α = 1 the coefficient is 0 (CVaR_1 = the mean); it grows without bound as α → 0.
//
//   at::Tensor cvar = GaussianCvar(mean, variance, alpha);   // elementwise, alpha in (0, 1]
#pragma once

#include <ATen/core/Tensor.h>

namespace rsd::agents::offline {

// φ(Φ⁻¹(α)) / α, elementwise; alpha must lie in (0, 1].
at::Tensor GaussianCvarCoefficient(const at::Tensor& alpha);

// μ − √variance · φ(Φ⁻¹(α)) / α, elementwise (broadcasting).
at::Tensor GaussianCvar(const at::Tensor& mean, const at::Tensor& variance, const at::Tensor& alpha);

}  // namespace rsd::agents::offline
