// RiskGuide: the critic plus a risk measure, as a sampling Guide: g = ∇_x ρ_α(z_φ(x^k, s_t, k))
// (paper eq. 11). Frame 0 is the condition, so its gradient is zeroed. Only the input gradient is
// computed; the critic's parameters receive none. With `fused` (the default) it runs on the fused
// DiT path (critic/fused_critic.h) where the critic's tensors allow it, else through autograd.
//
//   rsd::critic::RiskGuide guide(critic, rsd::risk::ParseRisk("cvar:0.1"));
//   at::Tensor g = guide.Gradient(x_t, t);    // [B, H+1, D], g[:, 0] == 0
#pragma once

#include <optional>
#include <vector>

#include "rsd/critic/fused_critic.h"
#include "rsd/critic/quantile_critic.h"
#include "rsd/diffusion/sampler.h"
#include "rsd/risk/risk_measure.h"

namespace rsd::critic {

class RiskGuide : public diffusion::Guide {
 public:
  // With `clean_time`, the critic was trained on clean plans (model.critic_input = "clean"): the
  // guide asks the sampler for x̂_0 and evaluates the critic on it at that diffusion time (t_min)
  // whatever the sampling step's t.
  RiskGuide(QuantileCritic critic, risk::RiskMeasure measure, bool fused = true,
            std::optional<double> clean_time = std::nullopt);
  at::Tensor Gradient(const at::Tensor& x, const at::Tensor& t) override;
  bool ReadsCleanEstimate() const override { return clean_time_.has_value(); }
  // ρ_α of the critic's quantiles for x at t, without gradients: [B].
  at::Tensor Objective(const at::Tensor& x, const at::Tensor& t);
  const risk::RiskMeasure& measure() const { return measure_; }
  bool fused() const { return fused_.has_value(); }

 private:
  QuantileCritic critic_;
  risk::RiskMeasure measure_;
  std::optional<FusedQuantileCritic> fused_;
  std::vector<double> weights_;  // measure_.Weights(N), for the fused path
  std::optional<double> clean_time_;

  at::Tensor CriticTime(const at::Tensor& t) const;
};

}  // namespace rsd::critic
