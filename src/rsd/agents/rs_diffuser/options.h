// RsDiffuserOptions: every setting of RS-Diffuser, with the paper's values as defaults, and the one
// place that maps config keys to fields (ReadRsDiffuserOptions).
//
// Config sections: [model] (horizon, planner_*, critic_*, invdyn_*), [diffusion] (schedule),
// [train] (steps, batch, lr, …), [plan] (sampler, steps, eta, risk, scale, candidates).
//
//   rsd::core::Config config = rsd::core::Config::FromFile("configs/pointmass_cpu.toml");
//   rsd::agents::RsDiffuserOptions options = rsd::agents::ReadRsDiffuserOptions(config);
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "rsd/core/config.h"
#include "rsd/diffusion/noise_schedule.h"
#include "rsd/diffusion/sampler.h"
#include "rsd/dynamics/inverse_dynamics.h"

namespace rsd::agents {

struct ModelOptions {
  int horizon = 32;  // H: plans hold H + 1 frames s_t … s_{t+H}
  int64_t planner_d_model = 256;
  int64_t planner_depth = 2;
  int64_t planner_heads = 8;
  int64_t critic_d_model = 256;
  int64_t critic_depth = 2;
  int64_t critic_heads = 8;
  int64_t quantiles = 32;
  bool monotone_quantiles = true;
  double kappa = 1.0;   // quantile Huber threshold (eq. 8)
  double gamma = 0.99;  // discount of the Monte Carlo return (eq. 6)
  dynamics::InverseDynamicsOptions invdyn;
  diffusion::ScheduleOptions schedule;
};

struct TrainOptions {
  int64_t steps = 1000000;
  int64_t batch = 256;
  double lr = 3e-4;          // Adam, all three models
  double ema_decay = 0.9999;
  int64_t log_every = 1000;
  int64_t checkpoint_every = 100000;
  double grad_clip = 0.0;    // 0: off
  uint64_t seed = 0;
  int threads = 1;           // intra-op threads (LibTorch)
  // Beyond the paper: train the critic on returns whose risky-step penalties are redrawn each time
  // a window is sampled (data/penalty_resampling.h), so its lower tail does not rest on the few
  // penalties the data happens to hold. Needs infos/penalty_shift in the dataset.
  bool resample_penalties = false;
  double penalty_probability = std::numeric_limits<double>::quiet_NaN();  // NaN: the data's rate
};

// Inference-time settings: none of these is baked into a trained model.
struct PlanOptions {
  diffusion::SamplerOptions sampler;  // ddim, 20 steps, guide_scale = w
  std::string risk = "cvar:0.1";      // or "none" for unguided sampling
  int candidates = 1;                 // plans per state, the best by ρ of the final plan is used
  int execute = 1;                    // planned actions executed per plan (open loop) before replanning
  // Denoiser, guidance and ranking on the fused DiT path (nn/fused_dit.h); false: LibTorch modules.
  // Same results within float rounding; the fused path is the fast one (docs/results/speed_cpu.md).
  bool fused = true;
};

struct RsDiffuserOptions {
  ModelOptions model;
  TrainOptions train;
  PlanOptions plan;
};

RsDiffuserOptions ReadRsDiffuserOptions(core::Config& config);

}  // namespace rsd::agents
