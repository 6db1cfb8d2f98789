// RsDiffuser: the planner, the distributional critic and the inverse dynamics of RS-Diffuser, with
// the normalizer, return scale and action bounds they were trained with (paper Algorithm 1).
//
// Training computes the three losses and their gradients on one batch of plan windows
// (ComputeLossesAndGradients). Acting plans for
// a whole batch of states at once: DDIM (or DDPM) sampling from the EMA planner, guided at every
// step by ∇_x ρ_α of the critic's quantiles; optionally several candidates per state ranked by ρ_α
// of the final plan; then f_ψ(s_t, ŝ_{t+1}) decodes the first action. The risk measure and guide
// scale are inference-time settings (SetPlanOptions), never part of the trained weights.
//
//   rsd::agents::RsDiffuser agent = rsd::agents::RsDiffuser::Load("runs/pm/checkpoints/latest");
//   agent.SetPlanOptions(plan_options);               // e.g. risk "cvar:0.1", scale 0.5
//   at::Tensor actions = agent.Act(observations);     // [B, obs_dim] → [B, act_dim], raw units
#pragma once

#include <ATen/core/Generator.h>

#include <filesystem>
#include <memory>
#include <optional>

#include "rsd/agents/policy.h"
#include "rsd/agents/rs_diffuser/options.h"
#include "rsd/critic/fused_critic.h"
#include "rsd/critic/quantile_critic.h"
#include "rsd/critic/risk_guide.h"
#include "rsd/data/normalizer.h"
#include "rsd/data/returns.h"
#include "rsd/data/window_sampler.h"
#include "rsd/diffusion/noise_schedule.h"
#include "rsd/dynamics/inverse_dynamics.h"
#include "rsd/nn/dit.h"
#include "rsd/nn/fused_dit.h"

namespace rsd::agents {

// What a model needs to know about its data, fixed at construction and stored in checkpoints.
struct TaskShape {
  int obs_dim = 0;
  int act_dim = 0;
  double act_low = -1.0;   // actions are mapped from [act_low, act_high] to [−1, 1]
  double act_high = 1.0;
  data::Normalizer normalizer;
  data::ReturnScale return_scale;
};

struct Losses {
  at::Tensor planner;  // L_plan (eq. 3/4)
  at::Tensor critic;   // L_dist (eq. 7), plus λ·critic_flags when model.critic_risky_head > 0
  at::Tensor critic_flags;  // the auxiliary risky-frame cross-entropy (undefined when off)
  at::Tensor invdyn;   // L_inv (eq. 5)
  at::Tensor ranking_critic;  // L_dist of the ranking critic on clean plans (undefined when off)
};

struct PlanResult {
  at::Tensor plans;      // [B, H+1, obs_dim] raw units, frame 0 = the given state
  at::Tensor quantiles;  // [B, N] critic quantiles of the final plans, raw return units
  at::Tensor rho;        // [B] ρ_α of those quantiles (mean when unguided), raw units
  at::Tensor actions;    // [B, act_dim] raw units: f_ψ(s_t, ŝ_{t+1})
  at::Tensor action_chunk;  // [B, K, act_dim] raw units: f_ψ(ŝ_{t+i}, ŝ_{t+i+1}), i < K = plan execute
};

struct PlanCounts {
  int64_t decisions = 0;
  int64_t denoiser_calls = 0;
  int64_t guide_calls = 0;
  std::vector<double> guide_rms_by_step;  // per sampling step, Σ over calls (diffusion::SamplerCounts)
  int64_t critic_rank_calls = 0;
};

class RsDiffuser : public Policy {
 public:
  RsDiffuser(const ModelOptions& options, TaskShape shape, uint64_t seed);

  const ModelOptions& options() const { return options_; }
  const TaskShape& shape() const { return shape_; }
  int frames() const { return options_.horizon + 1; }

  // Training: the three losses of Algorithm 1 on one batch, and their gradients accumulated into
  // the parameters' .grad (zero them first). Planner and critic see the same noised plans, so the
  // critic learns on exactly the inputs guidance will give it. With model.ranking_critic = "clean",
  // also the ranking critic's loss on the same windows, clean. With `critic_batch`, the critic
  // learns on that batch (noised on its own) instead: the trainer passes one that over-represents
  // the windows touching risky rows (train.critic_risky_fraction). With two or more intra-op
  // threads the planner's half and the critic's run side by side (the same bits as one thread).
  // With `row_groups` > 1 (train.row_groups) the rows are split into that many near-equal groups,
  // each computed as a data-parallel rank computes its share (every row's random numbers drawn, its
  // own rows kept), one intra-op thread each; their gradients are combined with the weights of the
  // losses' means, which gives the whole batch's gradient up to float rounding and the same bits at
  // any thread count. The returned losses are then detached.
  Losses ComputeLossesAndGradients(const data::PlanBatch& batch, at::Generator& generator,
                                   const data::PlanBatch* critic_batch = nullptr, int row_groups = 1);
  // The EMA copy of the planner follows the live one (DESIGN: decay 0.9999).
  void UpdateEma(double decay, int64_t step);

  // Inference. Parses options.risk ("none" disables guidance); throws on a bad spec.
  void SetPlanOptions(const PlanOptions& options);
  void SetInferenceSeed(uint64_t seed);
  PlanResult Plan(const at::Tensor& observations);
  at::Tensor Act(const at::Tensor& observations) override;
  at::Tensor ActChunk(const at::Tensor& observations) override;
  const PlanCounts& counts() const { return counts_; }

  // The unit-scale quantiles [B, N] that rank normalized clean plans [B, H+1, D], evaluated at
  // diffusion time t_min (used to rank candidates, by `rsd plan` and by tests): the ranking
  // critic's when the model has one, else the guiding critic's. With a ranking model set, its
  // CriticQuantiles, brought to this model's unit scale.
  at::Tensor CriticQuantiles(const at::Tensor& normalized_plans);
  // The guiding critic's unit-scale quantiles [B, N] of normalized clean plans noised to diffusion
  // time t ∈ [t_min, 1] (x_t = α_t x + σ_t ε, frame 0 kept clean, ε from the inference seed): what
  // guidance reads at that step, for checking the critic against the plans' known returns
  // (`rsd plan --score F --noise-time T`).
  at::Tensor NoisedCriticQuantiles(const at::Tensor& normalized_plans, double t);

  // Candidates (and the quantiles a plan reports) are scored by `ranker`'s critic instead of this
  // model's; guidance still uses this model's critic. Lets a critic that ranks clean plans well
  // (model.critic_input = "clean") rank for one that guides well (`rsd eval --rank-with RUN`).
  // The ranker must see plans the same way: same horizon, observation width and normalizer.
  void SetRankingModel(std::shared_ptr<RsDiffuser> ranker);

  // Modules, for optimizers and checkpoints.
  nn::DitDenoiser planner() const { return planner_; }
  nn::DitDenoiser planner_ema() const { return planner_ema_; }
  critic::QuantileCritic critic() const { return critic_; }
  critic::QuantileCritic ranking_critic() const { return ranking_critic_; }  // null unless "clean"
  dynamics::InverseDynamics& invdyn() const { return *invdyn_; }

  // Weights and task shape (no optimizer state) in `dir`; Load rebuilds the model from them.
  void SaveWeights(const std::filesystem::path& dir) const;
  static RsDiffuser LoadWeights(const std::filesystem::path& dir);

 private:
  // A row group's gradients, returned instead of accumulated into .grad: one per parameter of
  // `planner_params` and of `critic_half_params` (CriticHalfParameters()), undefined where unused.
  struct GroupGradients {
    const std::vector<at::Tensor>* planner_params = nullptr;
    const std::vector<at::Tensor>* critic_half_params = nullptr;
    std::vector<at::Tensor> planner, critic_half;
  };
  // One row group's losses, their gradients accumulated into .grad (into == nullptr) or returned.
  Losses GroupLossesAndGradients(const data::PlanBatch& batch, at::Generator& generator,
                                 const data::PlanBatch* critic_batch, GroupGradients* into);
  // The critic's, the inverse dynamics' and the ranking critic's parameters, in that order.
  std::vector<at::Tensor> CriticHalfParameters() const;
  at::Tensor UnitActions(const at::Tensor& raw) const;
  at::Tensor RawActions(const at::Tensor& unit) const;

  ModelOptions options_;
  TaskShape shape_;
  diffusion::NoiseSchedule schedule_;
  nn::DitDenoiser planner_{nullptr};
  nn::DitDenoiser planner_ema_{nullptr};
  critic::QuantileCritic critic_{nullptr};
  critic::QuantileCritic ranking_critic_{nullptr};
  std::shared_ptr<dynamics::InverseDynamics> invdyn_;
  PlanOptions plan_options_;
  std::optional<critic::RiskGuide> guide_;
  // The fused inference path (plan.fused): bound to planner_ema_'s and critic_'s own tensors.
  std::optional<nn::FusedDitDenoiser> fused_planner_;
  std::optional<critic::FusedQuantileCritic> fused_critic_;
  std::optional<critic::FusedQuantileCritic> fused_ranking_critic_;
  std::shared_ptr<RsDiffuser> ranker_;
  risk::RiskMeasure rank_measure_{risk::RiskKind::kMean, 0.0};
  at::Generator inference_generator_;
  PlanCounts counts_;
};

}  // namespace rsd::agents
