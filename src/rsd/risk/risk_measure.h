// Risk measures over predicted return quantiles: the objective ρ_α that guides RS-Diffuser's sampling.
//
// A critic predicts N quantiles z_1 ≤ … ≤ z_N of the return at the fixed midpoints τ_i = (2i−1)/(2N).
// Every measure rsd offers is a fixed weighted sum of those quantiles, so Apply is one matrix-vector
// product, differentiable in z:
//   cvar:α   lower-tail CVaR, mean of z_i with τ_i ≤ α                 (paper eq. 9; risk-averse)
//   upper:α  upper-tail mean, mean of z_i with τ_i ≥ 1−α               (paper eq. 10; risk-seeking)
//   var:α    VaR, z_j for the largest j with τ_j ≤ α                   (Table 3's VaR column)
//   mean     mean of all z_i                                          (risk-neutral)
//   wang:η   Wang's distortion g(τ)=Φ(Φ⁻¹(τ)+η), weights g(i/N)−g((i−1)/N); η<0 averse, η>0 seeking
// A tail that would hold no quantile (α < τ_1) keeps the single outermost one, so no measure is NaN.
//
//   rsd::risk::RiskMeasure cvar = rsd::risk::ParseRisk("cvar:0.1");
//   at::Tensor rho = cvar.Apply(quantiles);   // quantiles [B, N] ascending → rho [B]
#pragma once

#include <ATen/core/Tensor.h>

#include <string>
#include <string_view>
#include <vector>

namespace rsd::risk {

enum class RiskKind { kCvar, kUpper, kVar, kMean, kWang };

// The midpoint quantile fractions τ_i = (2i−1)/(2N), i = 1..N.
std::vector<double> QuantileMidpoints(int num_quantiles);

class RiskMeasure {
 public:
  RiskMeasure(RiskKind kind, double parameter);

  RiskKind kind() const { return kind_; }
  // α for cvar/upper/var, η for wang, unused (0) for mean.
  double parameter() const { return parameter_; }
  // The canonical spec string, e.g. "cvar:0.1"; ParseRisk(ToString()) gives the same measure.
  std::string ToString() const;

  // Weights w_i ≥ 0 with Σ w_i = 1 such that ρ = Σ w_i z_i for N ascending quantiles.
  std::vector<double> Weights(int num_quantiles) const;

  // quantiles [..., N] (ascending along the last axis) → ρ [...]; differentiable.
  at::Tensor Apply(const at::Tensor& quantiles) const;

 private:
  RiskKind kind_;
  double parameter_;
  // Weights(N) as a float64 tensor for the last N used; guidance calls Apply at every step.
  mutable at::Tensor cached_weights_;
};

// Parses "cvar:0.1", "upper:0.1", "var:0.05", "mean", "wang:-0.75". Anything else is an rsd::Error
// that lists the accepted forms.
RiskMeasure ParseRisk(std::string_view spec);

// Parses a comma-separated list ("cvar:0.05,cvar:0.1,mean"). `none` (no guidance) is kept by the
// caller, so it is not accepted here.
std::vector<RiskMeasure> ParseRiskList(std::string_view specs);

}  // namespace rsd::risk
