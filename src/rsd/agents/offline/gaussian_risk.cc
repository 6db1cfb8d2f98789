#include "rsd/agents/offline/gaussian_risk.h"

#include <torch/special.h>
#include <torch/torch.h>

#include <cmath>

#include "rsd/core/error.h"

namespace rsd::agents::offline {

at::Tensor GaussianCvarCoefficient(const at::Tensor& alpha) {
  RSD_CHECK((alpha > 0).all().item<bool>() && (alpha <= 1).all().item<bool>(), "CVaR levels must lie in (0, 1]");
  const at::Tensor x = torch::special::ndtri(alpha.clamp_max(1.0 - 1e-7));  // Φ⁻¹(1) = ∞, φ(∞) = 0
  return torch::exp(-0.5 * x * x) / std::sqrt(2.0 * M_PI) / alpha;
}

at::Tensor GaussianCvar(const at::Tensor& mean, const at::Tensor& variance, const at::Tensor& alpha) {
  return mean - variance.sqrt() * GaussianCvarCoefficient(alpha);
}

}  // namespace rsd::agents::offline
