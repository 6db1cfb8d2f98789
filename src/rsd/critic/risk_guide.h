// RiskGuide: the critic plus a risk measure, as a sampling Guide: g = ∇_x ρ_α(z_φ(x^k, s_t, k))
// (paper eq. 11). Frame 0 is the condition, so its gradient is zeroed. Only the input gradient is
// computed; the critic's parameters receive none.
//
//   rsd::critic::RiskGuide guide(critic, rsd::risk::ParseRisk("cvar:0.1"));
//   at::Tensor g = guide.Gradient(x_t, t);    // [B, H+1, D], g[:, 0] == 0
#pragma once

#include "rsd/critic/quantile_critic.h"
#include "rsd/diffusion/sampler.h"
#include "rsd/risk/risk_measure.h"

namespace rsd::critic {

class RiskGuide : public diffusion::Guide {
 public:
  RiskGuide(QuantileCritic critic, risk::RiskMeasure measure);
  at::Tensor Gradient(const at::Tensor& x, const at::Tensor& t) override;
  // ρ_α of the critic's quantiles for x at t, without gradients: [B].
  at::Tensor Objective(const at::Tensor& x, const at::Tensor& t);
  const risk::RiskMeasure& measure() const { return measure_; }

 private:
  QuantileCritic critic_;
  risk::RiskMeasure measure_;
};

}  // namespace rsd::critic
