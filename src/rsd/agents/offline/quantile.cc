#include "rsd/agents/offline/quantile.h"

#include <torch/torch.h>

#include "rsd/core/error.h"
#include "rsd/nn/row_draws.h"

namespace rsd::agents::offline {

at::Tensor QuantileHuberLoss(const at::Tensor& predicted, const at::Tensor& tau, const at::Tensor& target,
                             const at::Tensor& target_weight, double kappa, QuantileReduction reduction) {
  RSD_CHECK(kappa > 0.0, "quantile Huber kappa must be positive, got {}", kappa);
  RSD_CHECK(predicted.dim() == 2 && target.dim() == 2 && target.size(0) == predicted.size(0),
            "quantile loss needs predicted [B, N] and target [B, M], got [{}] and [{}]",
            fmt::join(predicted.sizes(), ", "), fmt::join(target.sizes(), ", "));
  const int64_t b = predicted.size(0), n = predicted.size(1), m = target.size(1);
  const at::Tensor tau_bn = tau.dim() == 1 ? tau.unsqueeze(0).expand({b, n}) : tau;
  RSD_CHECK(tau_bn.sizes() == predicted.sizes(), "quantile fractions [{}] must match predicted [{}, {}] (or be [{}])",
            fmt::join(tau.sizes(), ", "), b, n, n);
  RSD_CHECK(!target_weight.defined() || target_weight.sizes() == target.sizes(),
            "target weights [{}] must match the targets [{}, {}]", fmt::join(target_weight.sizes(), ", "), b, m);
  // u[b, i, j] = y[b, j] − z[b, i]: predicted along dim 1, targets along dim 2, τ with the predicted.
  const at::Tensor u = target.unsqueeze(1) - predicted.unsqueeze(2);  // [B, N, M]
  const at::Tensor abs_u = u.abs();
  const at::Tensor huber = torch::where(abs_u <= kappa, 0.5 * u.pow(2) / kappa, abs_u - 0.5 * kappa);
  const at::Tensor indicator = (u.detach() < 0).to(predicted.scalar_type());
  const at::Tensor rho = (tau_bn.unsqueeze(2) - indicator).abs() * huber;  // [B, N, M]
  const at::Tensor over_j = target_weight.defined() ? (rho * target_weight.unsqueeze(1)).sum(2) : rho.mean(2);
  const at::Tensor over_i = reduction == QuantileReduction::kSumOverPredicted ? over_j.sum(1) : over_j.mean(1);
  return over_i.mean();
}

Fractions IqnFractions(int64_t batch, int64_t n, at::Generator& generator, const core::RowSlice& rows) {
  RSD_CHECK(n >= 1, "need at least one quantile fraction, got {}", n);
  const at::Tensor u = nn::RandRows({batch, n}, generator, rows) + 0.1;
  const at::Tensor p = u / u.sum(1, true);
  const at::Tensor cumulative = p.cumsum(1);
  const at::Tensor previous = torch::cat({torch::zeros({batch, 1}), cumulative.slice(1, 0, n - 1)}, 1);
  return {0.5 * (previous + cumulative), p};
}

Fractions MidpointFractions(int64_t batch, int64_t n) {
  RSD_CHECK(n >= 1, "need at least one quantile fraction, got {}", n);
  const at::Tensor tau = (torch::arange(n, torch::kFloat32) + 0.5) / static_cast<double>(n);
  return {tau.unsqueeze(0).expand({batch, n}).contiguous(), torch::full({batch, n}, 1.0 / static_cast<double>(n))};
}

at::Tensor DistortionWeights(const at::Tensor& tau, const std::string& kind, double alpha, double clamp) {
  if (kind == "neutral") return torch::ones_like(tau);
  RSD_CHECK(kind == "cvar", "risk kind '{}' is unknown; use cvar or neutral", kind);
  RSD_CHECK(alpha > 0.0 && alpha <= 1.0, "CVaR level must lie in (0, 1], got {}", alpha);
  return ((tau < alpha).to(tau.scalar_type()) / alpha).clamp_max(clamp);
}

at::Tensor SharedUniformFractions(int64_t batch, int64_t n, double upper, at::Generator& generator) {
  return (at::rand({1, n}, generator) * upper).expand({batch, n});
}

}  // namespace rsd::agents::offline
