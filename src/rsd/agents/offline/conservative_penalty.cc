#include "rsd/agents/offline/conservative_penalty.h"

#include <torch/torch.h>

#include <cmath>

#include "rsd/core/error.h"
#include "rsd/nn/row_draws.h"

namespace rsd::agents::offline {

void CheckPenaltyUniformBox(const std::string& key, const std::string& value) {
  RSD_CHECK(value == "reference" || value == "actions",
            "{} '{}' is unknown; use reference (U(-1, 1) in environment units) or actions (the action bounds)",
            key, value);
}

PenaltyDensity MakePenaltyDensity(const AgentSpec& spec, bool entropy_in_env_units, const std::string& uniform_box) {
  CheckPenaltyUniformBox("penalty_uniform_box", uniform_box);
  const double half_range = 0.5 * (spec.act_high - spec.act_low), centre = 0.5 * (spec.act_high + spec.act_low);
  PenaltyDensity d;
  if (entropy_in_env_units) d.log_density_shift = -static_cast<double>(spec.act_dim) * std::log(half_range);
  if (uniform_box == "reference") {
    d.uniform_low = (-1.0 - centre) / half_range;
    d.uniform_high = (1.0 - centre) / half_range;
  }
  return d;
}

PenaltyActions DrawPenaltyActions(TanhGaussianActorImpl& actor, const at::Tensor& obs, const at::Tensor& next_obs,
                                  int64_t n, const PenaltyDensity& density, at::Generator& generator,
                                  const core::RowSlice& rows) {
  torch::NoGradGuard no_grad;
  PenaltyActions p;
  p.batch = obs.size(0);
  p.n = n;
  const int64_t act = actor.act_dim();
  const double width = density.uniform_high - density.uniform_low;
  p.states = obs.repeat_interleave(n, 0);
  p.uniform = nn::RandRows({p.batch * n, act}, generator, rows.Repeated(n)) * width + density.uniform_low;
  std::tie(p.policy, p.log_pi) = actor.SampleMany(obs, n, generator, rows);
  std::tie(p.policy_next, p.log_pi_next) = actor.SampleMany(next_obs, n, generator, rows);
  p.log_pi = p.log_pi + density.log_density_shift;
  p.log_pi_next = p.log_pi_next + density.log_density_shift;
  p.log_uniform = -static_cast<double>(act) * std::log(width) + density.log_density_shift;
  return p;
}

at::Tensor ImportanceLogSumExp(const PenaltyActions& p, const at::Tensor& uniform_values,
                               const at::Tensor& policy_values, const at::Tensor& policy_next_values,
                               double temperature) {
  const at::Tensor cat = torch::cat({uniform_values - p.log_uniform, policy_values - p.log_pi,
                                     policy_next_values - p.log_pi_next}, 1);  // [B·n, 3]
  const at::Tensor per_state = cat.view({p.batch, p.n, 3}).reshape({p.batch, 3 * p.n}) / temperature;
  return temperature * torch::logsumexp(per_state, 1, true);
}

PenaltyWeight::PenaltyWeight(double weight, double lagrange_gap, double lr)
    : weight_(weight), gap_(lagrange_gap), module_(std::make_shared<torch::nn::Module>()) {
  log_alpha_prime_ = module_->register_parameter("log_alpha_prime", torch::zeros({1}));
  optimizer_ = std::make_unique<torch::optim::Adam>(std::vector<at::Tensor>{log_alpha_prime_},
                                                    torch::optim::AdamOptions(lr));
  loss_ = torch::zeros({});
}

at::Tensor PenaltyWeight::Term(const at::Tensor& gap) {
  if (gap_ < 0.0) return weight_ * gap;
  alpha_prime_ = log_alpha_prime_.exp().clamp(0.0, 1e6);
  loss_ = loss_ - 0.5 * alpha_prime_ * (weight_ * gap.detach() - gap_);
  return alpha_prime_.detach() * (weight_ * gap - gap_);
}

void PenaltyWeight::Step(BatchPeers* peers) {
  if (gap_ >= 0.0) {
    optimizer_->zero_grad();
    loss_.backward();
    AverageGradients(peers, *optimizer_);
    optimizer_->step();
  }
  loss_ = torch::zeros({});
}

double PenaltyWeight::LogValue() const { return gap_ >= 0.0 ? alpha_prime_.item<double>() : weight_; }

std::vector<at::Tensor> JoinParameters(const torch::nn::Module& a, const torch::nn::Module& b) {
  std::vector<at::Tensor> params = a.parameters();
  for (const at::Tensor& p : b.parameters()) params.push_back(p);
  return params;
}

}  // namespace rsd::agents::offline
