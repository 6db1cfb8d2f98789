#include "rsd/diffusion/plan_noising.h"

#include <torch/torch.h>

#include "rsd/core/error.h"
#include "rsd/nn/row_draws.h"

namespace rsd::diffusion {

at::Tensor Inpaint(const at::Tensor& x, const at::Tensor& state) {
  return torch::cat({state.unsqueeze(1), x.narrow(1, 1, x.size(1) - 1)}, 1);
}

NoisedPlans NoisePlans(const NoiseSchedule& schedule, const at::Tensor& plan, at::Generator& generator,
                       const core::RowSlice& rows, double time_power) {
  RSD_CHECK(plan.dim() == 3 && plan.size(1) >= 2, "plans must be [B, H+1, D] with H ≥ 1, got [{}]",
            fmt::join(plan.sizes(), ", "));
  const int64_t b = plan.size(0);
  const double t_min = schedule.options().t_min;
  NoisedPlans out;
  RSD_CHECK(time_power > 0.0, "the diffusion times' power must be positive, got {}", time_power);
  const at::Tensor u = nn::RandRows({b}, generator, rows);
  out.t = (time_power == 1.0 ? u : u.pow(time_power)) * (1.0 - t_min) + t_min;
  out.noise = nn::RandnRows({b, plan.size(1), plan.size(2)}, generator, rows);
  out.noise.select(1, 0).zero_();
  out.x_t = NoiseTo(schedule, plan, out.t, out.noise);
  return out;
}

at::Tensor NoiseTo(const NoiseSchedule& schedule, const at::Tensor& plan, const at::Tensor& t, const at::Tensor& noise) {
  const at::Tensor alpha_bar = schedule.AlphaBar(t).view({plan.size(0), 1, 1});
  return Inpaint(alpha_bar.sqrt() * plan + (1 - alpha_bar).sqrt() * noise, plan.select(1, 0));
}

at::Tensor MaskedEpsilonLoss(const at::Tensor& predicted, const at::Tensor& noise,
                             const at::Tensor& weights) {
  const int64_t frames = predicted.size(1);
  const at::Tensor err = (predicted.narrow(1, 1, frames - 1) - noise.narrow(1, 1, frames - 1)).pow(2);
  const at::Tensor per_sample = err.mean({1, 2});  // [B]
  return weights.defined() ? (per_sample * weights).mean() : per_sample.mean();
}

}  // namespace rsd::diffusion
