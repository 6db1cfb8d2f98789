#include "rsd/agents/offline/action_diffusion.h"

#include <torch/torch.h>

#include <cmath>

#include "rsd/core/error.h"
#include "rsd/nn/row_draws.h"

namespace rsd::agents::offline {

ActionDiffusionImpl::ActionDiffusionImpl(const ActionDiffusionOptions& o) : options_(o) {
  RSD_CHECK(o.steps >= 1, "the action diffusion needs at least 1 step, got {}", o.steps);
  RSD_CHECK(o.time_dim >= 4 && o.time_dim % 2 == 0, "the step embedding needs an even width ≥ 4, got {}", o.time_dim);
  time1_ = register_module("time1", torch::nn::Linear(o.time_dim, 2 * o.time_dim));
  time2_ = register_module("time2", torch::nn::Linear(2 * o.time_dim, o.time_dim));
  body_ = register_module("body", nn::Mlp(nn::MlpOptions{o.act_dim + o.time_dim + o.obs_dim, o.hidden, o.act_dim,
                                                         o.hidden_layers, "mish"}));
  // vp_beta_schedule (helpers.py): α_t = exp(−β_min/T − ½(β_max − β_min)(2t − 1)/T²), t = 1..T.
  const double T = static_cast<double>(o.steps);
  const at::Tensor t = torch::arange(1, o.steps + 1, torch::kFloat64);
  const at::Tensor alpha = torch::exp(-o.beta_min / T - 0.5 * (o.beta_max - o.beta_min) * (2.0 * t - 1.0) / (T * T));
  const at::Tensor beta = 1.0 - alpha;
  const at::Tensor alpha_bar = torch::cumprod(alpha, 0);
  const at::Tensor alpha_bar_prev = torch::cat({torch::ones({1}, torch::kFloat64), alpha_bar.slice(0, 0, o.steps - 1)});
  // Posterior q(x_{t−1} | x_t, x_0) (DDPM eq. 6–7): mean = c0·x_0 + ct·x_t, variance β̃_t.
  const at::Tensor variance = beta * (1.0 - alpha_bar_prev) / (1.0 - alpha_bar);
  const auto keep = [&](const char* name, const at::Tensor& value) {
    return register_buffer(name, value.to(torch::kFloat32));
  };
  sqrt_alpha_bar_ = keep("sqrt_alpha_bar", alpha_bar.sqrt());
  sqrt_one_minus_alpha_bar_ = keep("sqrt_one_minus_alpha_bar", (1.0 - alpha_bar).sqrt());
  sqrt_recip_alpha_bar_ = keep("sqrt_recip_alpha_bar", (1.0 / alpha_bar).sqrt());
  sqrt_recip_minus_one_ = keep("sqrt_recip_minus_one", (1.0 / alpha_bar - 1.0).sqrt());
  posterior_mean_x0_ = keep("posterior_mean_x0", beta * alpha_bar_prev.sqrt() / (1.0 - alpha_bar));
  posterior_mean_xt_ = keep("posterior_mean_xt", (1.0 - alpha_bar_prev) * alpha.sqrt() / (1.0 - alpha_bar));
  // The reference clamps the variance at 1e-20 before the log (the first step's β̃ is 0).
  posterior_log_variance_ = keep("posterior_log_variance", variance.clamp_min(1e-20).log());
}

at::Tensor ActionDiffusionImpl::Epsilon(const at::Tensor& noisy, const at::Tensor& step, const at::Tensor& obs) {
  // SinusoidalPosEmb (helpers.py): frequencies exp(−k·ln(10⁴)/(half − 1)), k = 0..half−1; [sin, cos].
  const int64_t half = options_.time_dim / 2;
  const at::Tensor frequencies =
      torch::exp(torch::arange(half, noisy.options()) * (-std::log(10000.0) / static_cast<double>(half - 1)));
  const at::Tensor phase = step.to(noisy.scalar_type()).unsqueeze(1) * frequencies.unsqueeze(0);
  const at::Tensor embedded = time2_->forward(torch::mish(time1_->forward(torch::cat({phase.sin(), phase.cos()}, 1))));
  return body_->forward(torch::cat({noisy, embedded, obs}, 1));
}

at::Tensor ActionDiffusionImpl::Loss(const at::Tensor& obs, const at::Tensor& actions, at::Generator& generator,
                                     const core::RowSlice& rows) {
  const int64_t batch = actions.size(0);
  const at::Tensor step = nn::RandintRows(0, options_.steps, batch, generator, rows);
  const at::Tensor noise = nn::RandnRows(actions.sizes(), generator, rows, actions.options());
  const at::Tensor noisy =
      sqrt_alpha_bar_.index({step}).unsqueeze(1) * actions + sqrt_one_minus_alpha_bar_.index({step}).unsqueeze(1) * noise;
  return (Epsilon(noisy, step, obs) - noise).pow(2).mean();
}

at::Tensor ActionDiffusionImpl::Sample(const at::Tensor& obs, at::Generator& generator, const core::RowSlice& rows) {
  const int64_t batch = obs.size(0);
  at::Tensor x = nn::RandnRows({batch, options_.act_dim}, generator, rows, obs.options());
  for (int64_t t = options_.steps - 1; t >= 0; --t) {
    const at::Tensor step = torch::full({batch}, t, torch::kLong);
    const at::Tensor x0 =
        (sqrt_recip_alpha_bar_[t] * x - sqrt_recip_minus_one_[t] * Epsilon(x, step, obs)).clamp(-1.0, 1.0);
    const at::Tensor mean = posterior_mean_x0_[t] * x0 + posterior_mean_xt_[t] * x;
    if (t > 0) {
      x = mean + (0.5 * posterior_log_variance_[t]).exp() * nn::RandnRows(x.sizes(), generator, rows, x.options());
    } else {
      x = mean;
    }
  }
  return x.clamp(-1.0, 1.0);
}

}  // namespace rsd::agents::offline
