#include "rsd/critic/risk_guide.h"

#include <torch/torch.h>

namespace rsd::critic {

RiskGuide::RiskGuide(QuantileCritic critic, risk::RiskMeasure measure)
    : critic_(std::move(critic)), measure_(measure) {}

at::Tensor RiskGuide::Gradient(const at::Tensor& x, const at::Tensor& t) {
  torch::AutoGradMode enable_grad(true);  // sampling runs under NoGradGuard; guidance needs autograd
  const at::Tensor input = x.detach().requires_grad_(true);
  const at::Tensor rho = measure_.Apply(critic_->forward(input, t)).sum();
  at::Tensor grad = torch::autograd::grad({rho}, {input})[0];
  grad.select(1, 0).zero_();
  return grad;
}

at::Tensor RiskGuide::Objective(const at::Tensor& x, const at::Tensor& t) {
  torch::NoGradGuard no_grad;
  return measure_.Apply(critic_->forward(x, t));
}

}  // namespace rsd::critic
