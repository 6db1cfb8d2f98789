#include "rsd/agents/offline/behavior_vae.h"

#include <torch/torch.h>

#include "rsd/nn/row_draws.h"

namespace rsd::agents::offline {

BehaviorVaeImpl::BehaviorVaeImpl(const BehaviorVaeOptions& o) : latent_(o.latent > 0 ? o.latent : 2 * o.act_dim) {
  e1_ = register_module("e1", torch::nn::Linear(o.obs_dim + o.act_dim, o.hidden));
  e2_ = register_module("e2", torch::nn::Linear(o.hidden, o.hidden));
  mean_ = register_module("mean", torch::nn::Linear(o.hidden, latent_));
  log_std_ = register_module("log_std", torch::nn::Linear(o.hidden, latent_));
  d1_ = register_module("d1", torch::nn::Linear(o.obs_dim + latent_, o.hidden));
  d2_ = register_module("d2", torch::nn::Linear(o.hidden, o.hidden));
  d3_ = register_module("d3", torch::nn::Linear(o.hidden, o.act_dim));
}

at::Tensor BehaviorVaeImpl::DecodeLatent(const at::Tensor& obs, const at::Tensor& z) {
  at::Tensor h = torch::relu(d1_->forward(torch::cat({obs, z}, 1)));
  h = torch::relu(d2_->forward(h));
  return torch::tanh(d3_->forward(h));
}

at::Tensor BehaviorVaeImpl::Loss(const at::Tensor& obs, const at::Tensor& actions, at::Generator& generator,
                                 const core::RowSlice& rows) {
  at::Tensor h = torch::relu(e1_->forward(torch::cat({obs, actions}, 1)));
  h = torch::relu(e2_->forward(h));
  const at::Tensor mean = mean_->forward(h);
  const at::Tensor log_std = log_std_->forward(h).clamp(-4.0, 15.0);
  const at::Tensor std = log_std.exp();
  const at::Tensor z = mean + std * nn::RandnRows(mean.sizes(), generator, rows);
  const at::Tensor reconstruction = DecodeLatent(obs, z);
  const at::Tensor mse = (reconstruction - actions).pow(2).mean();
  // KL(N(μ, σ²) ‖ N(0, I)) per latent dimension, averaged (BCQ's form).
  const at::Tensor kl = -0.5 * (1 + (2 * log_std) - mean.pow(2) - std.pow(2)).mean();
  return mse + 0.5 * kl;
}

at::Tensor BehaviorVaeImpl::Decode(const at::Tensor& obs, bool sample, at::Generator& generator,
                                   const core::RowSlice& rows) {
  const std::vector<int64_t> shape = {obs.size(0), latent_};
  const at::Tensor z = sample ? nn::RandnRows(shape, generator, rows).clamp(-0.5, 0.5) : torch::zeros(shape);
  return DecodeLatent(obs, z);
}

BehaviorVaeStopImpl::BehaviorVaeStopImpl(const BehaviorVaeStopOptions& o) : o_(o) {
  history_ = register_buffer("history", torch::zeros({o.window}, torch::kFloat64));
  recorded_ = register_buffer("recorded", torch::zeros({}, torch::kInt64));
  calm_checks_ = register_buffer("calm_checks", torch::zeros({}, torch::kInt64));
  stopped_ = register_buffer("stopped", torch::zeros({}, torch::kInt64));
}

bool BehaviorVaeStopImpl::Record(int64_t step, double loss) {
  if (stopped() || step % o_.check_every != 0) return stopped();
  const int64_t n = recorded_.item<int64_t>();
  history_.narrow(0, n % o_.window, 1).fill_(loss);
  recorded_.fill_(n + 1);
  if (step < o_.min_steps || n + 1 < o_.window) return false;
  const double spread = (history_.max() - history_.min()).item<double>();
  calm_checks_.fill_(spread <= o_.spread ? calm_checks_.item<int64_t>() + 1 : 0);
  if (calm_checks_.item<int64_t>() >= o_.patience) stopped_.fill_(1);
  return stopped();
}

bool BehaviorVaeStopImpl::stopped() const { return stopped_.item<int64_t>() != 0; }

}  // namespace rsd::agents::offline
