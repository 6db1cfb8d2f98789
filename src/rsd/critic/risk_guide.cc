#include "rsd/critic/risk_guide.h"

#include <torch/torch.h>

namespace rsd::critic {
namespace {

// Turns off requires_grad on a module's parameters for a scope and restores it after, so autograd
// records no weight-gradient edges at all for a pass that needs only the input gradient (the
// backward prunes them anyway, but building them costs ~4% of a guided step: bench/kernels_bench
// BM_GuideGradient).
class FrozenParameters {
 public:
  explicit FrozenParameters(torch::nn::Module& module) {
    for (at::Tensor& p : module.parameters()) {
      if (p.requires_grad()) {
        p.requires_grad_(false);
        frozen_.push_back(p);
      }
    }
  }
  ~FrozenParameters() {
    for (at::Tensor& p : frozen_) p.requires_grad_(true);
  }
  FrozenParameters(const FrozenParameters&) = delete;
  FrozenParameters& operator=(const FrozenParameters&) = delete;

 private:
  std::vector<at::Tensor> frozen_;
};

}  // namespace

RiskGuide::RiskGuide(QuantileCritic critic, risk::RiskMeasure measure, bool fused,
                     std::optional<double> clean_time)
    : critic_(std::move(critic)), measure_(measure), clean_time_(clean_time) {
  if (fused && FusedQuantileCritic::Supported(*critic_)) {
    fused_.emplace(*critic_);
    weights_ = measure_.Weights(static_cast<int>(critic_->options().quantiles));
  }
}

at::Tensor RiskGuide::CriticTime(const at::Tensor& t) const {
  return clean_time_ ? torch::full_like(t, *clean_time_) : t;
}

at::Tensor RiskGuide::Gradient(const at::Tensor& x, const at::Tensor& noise_time) {
  const at::Tensor t = CriticTime(noise_time);
  if (fused_) {
    at::Tensor grad = fused_->WeightedGradient(x, t, weights_);
    grad.select(1, 0).zero_();
    return grad;
  }
  torch::AutoGradMode enable_grad(true);  // sampling runs under NoGradGuard; guidance needs autograd
  const FrozenParameters frozen(*critic_);
  const at::Tensor input = x.detach().requires_grad_(true);
  const at::Tensor rho = measure_.Apply(critic_->forward(input, t)).sum();
  at::Tensor grad = torch::autograd::grad({rho}, {input})[0];
  grad.select(1, 0).zero_();
  return grad;
}

at::Tensor RiskGuide::Objective(const at::Tensor& x, const at::Tensor& noise_time) {
  torch::NoGradGuard no_grad;
  const at::Tensor t = CriticTime(noise_time);
  return measure_.Apply(fused_ ? fused_->Quantiles(x, t) : critic_->forward(x, t));
}

}  // namespace rsd::critic
