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
  // Beyond the paper: weight λ of an auxiliary loss that teaches the critic's trunk which frames of
  // a plan are risky (per-frame logits against infos/risky, binary cross-entropy). 0 = off, and the
  // critic has no such head; > 0 needs infos/risky in the training data. Part of the model file.
  double critic_risky_head = 0.0;
  // What the critic learns from and guidance shows it. "noisy" (the paper, §4.3): noised plans x^k
  // at the planner's training times, guided at x_k. "clean": clean data windows at t_min, guided
  // on the denoiser's estimate x̂_0 (diffusion::Guide::ReadsCleanEstimate) — all of its capacity
  // goes to telling clean plans apart (docs/results/pointmass_cpu.md, session 7).
  std::string critic_input = "noisy";
  // Where on the diffusion time line the noisy critic learns. Eq. 7 takes an expectation over k
  // without saying which law; 1 (the default) is uniform, and the critic reads the planner's own
  // draw (t, ε). p ≠ 1: the critic draws its own, t = t_min + (1 − t_min)·u^p with u ~ U(0, 1),
  // so p > 1 gives the nearly clean plans, where crossing and detour differ most, a larger share
  // of its batches (P(t < τ) ≈ τ^(1/p)). Training only; part of the model file. Ignored when
  // critic_input = "clean" (that critic only ever sees t_min).
  double critic_time_power = 1.0;
  // Beyond the paper: a second critic that only ranks. "clean": a quantile critic of the same
  // widths, trained beside the guiding one on clean data windows at t_min, scores the final
  // candidates (and the quantiles a plan reports); guidance keeps the critic above. One run gives
  // what `rsd eval --rank-with` needs two for (docs/results/pointmass_cpu.md, session 8).
  // "none" (the paper): the guiding critic ranks. Part of the model file.
  std::string ranking_critic = "none";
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
  int threads = 0;           // intra-op threads (LibTorch); 0: every core this process may use
  // Row groups a step's batch is split into, one intra-op thread each (RsDiffuser::
  // ComputeLossesAndGradients): the step's work balanced over two cores, the same bits at any
  // thread count. 1: the whole batch in one pass, the arithmetic of runs before session 26.
  int row_groups = 2;
  // Precision of the training products (nn/packed_linear.h): "fp32", or "bf16" (CPUs with AMX-BF16
  // or AVX512-BF16: BF16 operands, FP32 sums, for the DiT layers' products). A speed option: it changes results by
  // rounding (docs/results/speed_cpu.md, "The training step: fused operations and AMX-BF16").
  std::string products = "fp32";
  // Beyond the paper: train the critic on returns whose risky-step penalties are redrawn each time
  // a window is sampled (data/penalty_resampling.h), so its lower tail does not rest on the few
  // penalties the data happens to hold. Needs infos/penalty_shift in the dataset.
  bool resample_penalties = false;
  double penalty_probability = std::numeric_limits<double>::quiet_NaN();  // NaN: the data's rate
  // Beyond the paper: the critic gets a batch of its own in which this fraction of the windows is
  // drawn from those that show a risky row (infos/risky), the rest uniformly; 0 = the planner's
  // batch, as in the paper. The few windows that decide the lower tail are seen more often.
  double critic_risky_fraction = 0.0;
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
  // The fused path's products: "fp32", or "bf16" for BF16 operands with FP32 sums on AMX-BF16
  // tiles, else AVX512-BF16's vdpbf16ps (nn/packed_linear.h, SetPlanningProducts; CPUs with one of
  // them). Needs fused = true.
  std::string products = "fp32";
};

struct RsDiffuserOptions {
  ModelOptions model;
  TrainOptions train;
  PlanOptions plan;
};

// Checks every model option lies where a model can be built from it (positive sizes that fit in
// memory, heads dividing widths, known kinds); `where` names the source (a config or model.json)
// in the error. ReadRsDiffuserOptions and ReadModelFile both call it, so a damaged or hand-edited
// model.json is an error before anything is allocated.
void CheckModelOptions(const ModelOptions& options, const std::string& where);

// plan.products names a known precision and, if not FP32, comes with the fused path (the LibTorch
// modules run FP32 only). Whether the CPU has BF16 products is checked where it is applied.
void CheckPlanProducts(const PlanOptions& options);

RsDiffuserOptions ReadRsDiffuserOptions(core::Config& config);

}  // namespace rsd::agents
