#include "rsd/agents/rs_diffuser/rs_diffuser.h"

#include <torch/torch.h>

#include "rsd/agents/rs_diffuser/model_file.h"
#include "rsd/core/atomic_file.h"
#include "rsd/core/error.h"
#include "rsd/diffusion/plan_noising.h"
#include "rsd/nn/ema.h"
#include "rsd/nn/packed_linear.h"
#include "rsd/nn/parallel_bands.h"

namespace rsd::agents {
namespace {

nn::DitOptions PlannerOptions(const ModelOptions& o, int obs_dim) {
  nn::DitOptions d;
  d.in_dim = obs_dim;
  d.frames = o.horizon + 1;
  d.d_model = o.planner_d_model;
  d.depth = o.planner_depth;
  d.heads = o.planner_heads;
  return d;
}

critic::QuantileCriticOptions CriticOptions(const ModelOptions& o, int obs_dim) {
  critic::QuantileCriticOptions c;
  c.trunk.in_dim = obs_dim;
  c.trunk.frames = o.horizon + 1;
  c.trunk.d_model = o.critic_d_model;
  c.trunk.depth = o.critic_depth;
  c.trunk.heads = o.critic_heads;
  c.quantiles = o.quantiles;
  c.monotone = o.monotone_quantiles;
  c.frame_flag_head = o.critic_risky_head > 0.0;
  return c;
}

}  // namespace

RsDiffuser::RsDiffuser(const ModelOptions& options, TaskShape shape, uint64_t seed)
    : options_(options),
      shape_(std::move(shape)),
      schedule_(options.schedule),
      inference_generator_(at::detail::createCPUGenerator(seed)) {
  RSD_CHECK(shape_.obs_dim > 0 && shape_.act_dim > 0, "model needs positive obs/act widths");
  RSD_CHECK(shape_.act_high > shape_.act_low, "action bounds [{}, {}] are empty", shape_.act_low,
            shape_.act_high);
  RSD_CHECK(shape_.normalizer.dim() == shape_.obs_dim, "normalizer width {} ≠ obs_dim {}",
            shape_.normalizer.dim(), shape_.obs_dim);
  // Weight initialisation draws from torch's global generator: seed it so a seed fixes the model.
  torch::manual_seed(seed);
  planner_ = nn::DitDenoiser(PlannerOptions(options, shape_.obs_dim));
  planner_ema_ = nn::DitDenoiser(PlannerOptions(options, shape_.obs_dim));
  nn::CopyWeights(*planner_ema_, *planner_);
  for (auto& p : planner_ema_->parameters()) p.requires_grad_(false);
  critic_ = critic::QuantileCritic(CriticOptions(options, shape_.obs_dim));
  invdyn_ = dynamics::MakeInverseDynamics(options.invdyn, shape_.obs_dim, shape_.act_dim);
  // Built last, so the other modules start from the same weights with or without it.
  if (options.ranking_critic == "clean") {
    critic::QuantileCriticOptions ranking = CriticOptions(options, shape_.obs_dim);
    ranking.frame_flag_head = false;
    ranking_critic_ = critic::QuantileCritic(ranking);
  }
  SetPlanOptions(plan_options_);
}

at::Tensor RsDiffuser::UnitActions(const at::Tensor& raw) const {
  return (raw - shape_.act_low) / (shape_.act_high - shape_.act_low) * 2.0 - 1.0;
}

at::Tensor RsDiffuser::RawActions(const at::Tensor& unit) const {
  return (unit + 1.0) * 0.5 * (shape_.act_high - shape_.act_low) + shape_.act_low;
}

std::vector<at::Tensor> RsDiffuser::CriticHalfParameters() const {
  std::vector<at::Tensor> params = critic_->parameters();
  for (const at::Tensor& p : invdyn_->module()->parameters()) params.push_back(p);
  if (ranking_critic_) {
    for (const at::Tensor& p : ranking_critic_->parameters()) params.push_back(p);
  }
  return params;
}

Losses RsDiffuser::GroupLossesAndGradients(const data::PlanBatch& batch, at::Generator& generator,
                                           const data::PlanBatch* critic_batch, GroupGradients* into) {
  Losses losses;
  // The noise first, on this thread and in a fixed order (planner's, then the critic's own batch's),
  // so that the draws do not depend on how the two halves below are scheduled. Only the inverse
  // dynamics draws inside its half (the diffusion decoder's k and ε), and nothing else draws then.
  const diffusion::NoisedPlans noised = diffusion::NoisePlans(schedule_, batch.plan, generator, batch.slice);
  const data::PlanBatch& cb = critic_batch != nullptr ? *critic_batch : batch;
  at::Tensor critic_x, critic_t;
  if (options_.critic_input == "clean") {
    critic_x = cb.plan;
    critic_t = torch::full({cb.plan.size(0)}, options_.schedule.t_min, torch::kFloat32);
  } else if (critic_batch != nullptr || options_.critic_time_power != 1.0) {
    // The critic's own draw: its own batch, or its own law of diffusion times (critic_time_power).
    const diffusion::NoisedPlans critic_noised =
        diffusion::NoisePlans(schedule_, cb.plan, generator, cb.slice, options_.critic_time_power);
    critic_x = critic_noised.x_t;
    critic_t = critic_noised.t;
  } else {
    critic_x = noised.x_t.detach();
    critic_t = noised.t;
  }

  // The planner's loss and the rest touch disjoint parameters and share no tensor that needs a
  // gradient (the critic reads the noised plans detached), so their forward and backward passes run
  // side by side on two intra-op threads. Each parameter's gradient is computed exactly as one
  // backward of the summed losses computes it, so the bits do not depend on the thread count.
  // With `into`, each half returns its gradients instead (torch::autograd::grad).
  const auto differentiate = [](const at::Tensor& loss, const std::vector<at::Tensor>* params,
                                std::vector<at::Tensor>* grads) {
    if (grads == nullptr) {
      loss.backward();
      return;
    }
    *grads = torch::autograd::grad({loss}, *params, /*grad_outputs=*/{}, /*retain_graph=*/false,
                                   /*create_graph=*/false, /*allow_unused=*/true);
  };
  const auto planner_half = [&] {
    losses.planner = diffusion::MaskedEpsilonLoss(planner_->forward(noised.x_t, noised.t), noised.noise);
    differentiate(losses.planner, into ? into->planner_params : nullptr, into ? &into->planner : nullptr);
  };
  const auto critic_half = [&] {
    // Critic targets: Monte Carlo returns in the unit scale [−1, 1] (DESIGN; stored with the model).
    auto [quantiles, flag_logits] = critic_->ForwardWithFrameFlags(critic_x, critic_t);
    losses.critic = critic::QuantileHuberLoss(quantiles, shape_.return_scale.ToUnit(cb.returns), options_.kappa);
    if (flag_logits.defined()) {
      // Auxiliary: which frames of the clean plan are risky, read from the noisy one (the posterior
      // at high noise, exact near k = 0). Shapes the trunk's features; the quantiles never read it.
      RSD_CHECK(cb.frame_flags.defined(), "model.critic_risky_head needs per-frame risky flags in the batch");
      losses.critic_flags = torch::binary_cross_entropy_with_logits(flag_logits, cb.frame_flags);
      losses.critic = losses.critic + options_.critic_risky_head * losses.critic_flags;
    }
    losses.invdyn = invdyn_->Loss(batch.state, batch.next_state, UnitActions(batch.action), batch.has_next,
                                  generator, batch.slice);
    at::Tensor total = losses.critic + losses.invdyn;
    if (ranking_critic_) {
      // The ranker only ever scores final (clean) plans, so it learns on clean windows at t_min.
      const at::Tensor t_min = torch::full({cb.plan.size(0)}, options_.schedule.t_min, torch::kFloat32);
      losses.ranking_critic = critic::QuantileHuberLoss(ranking_critic_->forward(cb.plan, t_min),
                                                        shape_.return_scale.ToUnit(cb.returns), options_.kappa);
      total = total + losses.ranking_critic;
    }
    differentiate(total, into ? into->critic_half_params : nullptr, into ? &into->critic_half : nullptr);
  };
  nn::SideBySide(planner_half, critic_half);
  return losses;
}

Losses RsDiffuser::ComputeLossesAndGradients(const data::PlanBatch& batch, at::Generator& generator,
                                             const data::PlanBatch* critic_batch, int row_groups) {
  const int64_t b = batch.plan.size(0);
  RSD_CHECK(row_groups >= 1 && row_groups <= b,
            "train.row_groups must lie in [1, the batch's {} rows{}], got {}; lower it or raise train.batch", b,
            batch.slice.total > 0 ? " on this process" : "", row_groups);
  if (row_groups == 1) return GroupLossesAndGradients(batch, generator, critic_batch, nullptr);

  // Row groups: each computes what a data-parallel rank computes for its share of the batch (the
  // random numbers of every row drawn, its own kept: core/row_slice.h), from the same generator
  // state — group 0 on `generator`, which so ends where the one-group step leaves it, the others on
  // copies. The groups run on one intra-op thread each and return their gradients instead of
  // accumulating them, so none writes what another reads.
  std::vector<data::PlanBatch> groups;
  std::vector<data::PlanBatch> critic_groups;
  std::vector<at::Generator> generators;
  for (int g = 0; g < row_groups; ++g) {
    const int64_t first = b * g / row_groups, rows = b * (g + 1) / row_groups - first;
    groups.push_back(batch.Rows(first, rows));
    if (critic_batch != nullptr) critic_groups.push_back(critic_batch->Rows(first, rows));
    if (g == 0) {
      generators.push_back(generator);
    } else {
      // A copy of the generator's state (mt19937 and the cached normal): LibTorch 1.13's
      // Generator::clone() leaks the clone (one reference too many), so set_state instead.
      at::Generator copy = at::detail::createCPUGenerator();
      copy.set_state(generator.get_state());
      generators.push_back(copy);
    }
  }
  const std::vector<at::Tensor> planner_params = planner_->parameters();
  const std::vector<at::Tensor> critic_half_params = CriticHalfParameters();
  std::vector<GroupGradients> grads(row_groups, GroupGradients{&planner_params, &critic_half_params, {}, {}});
  std::vector<Losses> group_losses(row_groups);
  nn::ForEachTask(row_groups, [&](int64_t g) {
    group_losses[g] = GroupLossesAndGradients(groups[g], generators[g], critic_batch ? &critic_groups[g] : nullptr,
                                              &grads[g]);
  });

  // Every loss is a mean over the group's rows, the inverse dynamics' over its rows with a successor
  // (eq. 5's mask): weigh each group's share by its count, as the whole batch's mean does.
  std::vector<double> row_weight(row_groups), successor_weight(row_groups, 0.0);
  double successors = 0.0;
  for (int g = 0; g < row_groups; ++g) {
    row_weight[g] = static_cast<double>(groups[g].plan.size(0)) / static_cast<double>(b);
    successor_weight[g] = groups[g].has_next.sum().item<double>();
    successors += successor_weight[g];
  }
  for (double& w : successor_weight) w = successors > 0.0 ? w / successors : 0.0;
  // Σ_g w_g·grad_g in group order, accumulated into the parameter's .grad.
  const auto accumulate = [&](const at::Tensor& param, const auto& grad_of, const std::vector<double>& weights) {
    at::Tensor sum;
    for (int g = 0; g < row_groups; ++g) {
      const at::Tensor& part = grad_of(g);
      if (!part.defined() || weights[g] == 0.0) continue;
      at::Tensor term = part * weights[g];
      sum = sum.defined() ? sum.add_(term) : term;
    }
    if (!sum.defined()) return;
    at::Tensor& grad = param.mutable_grad();
    grad = grad.defined() ? grad.add_(sum) : sum;
  };
  for (size_t i = 0; i < planner_params.size(); ++i) {
    accumulate(planner_params[i], [&](int g) -> const at::Tensor& { return grads[g].planner[i]; }, row_weight);
  }
  // CriticHalfParameters() order: the critic's, the inverse dynamics', the ranking critic's.
  const size_t invdyn_first = critic_->parameters().size();
  const size_t invdyn_end = invdyn_first + invdyn_->module()->parameters().size();
  for (size_t i = 0; i < critic_half_params.size(); ++i) {
    const bool invdyn = i >= invdyn_first && i < invdyn_end;
    accumulate(critic_half_params[i], [&](int g) -> const at::Tensor& { return grads[g].critic_half[i]; },
               invdyn ? successor_weight : row_weight);
  }
  const auto combine = [&](at::Tensor Losses::*loss, const std::vector<double>& weights) {
    at::Tensor sum;
    for (int g = 0; g < row_groups; ++g) {
      const at::Tensor& part = group_losses[g].*loss;
      if (!part.defined()) return at::Tensor();
      sum = sum.defined() ? sum + part.detach() * weights[g] : part.detach() * weights[g];
    }
    return sum;
  };
  Losses losses;
  losses.planner = combine(&Losses::planner, row_weight);
  losses.critic = combine(&Losses::critic, row_weight);
  losses.critic_flags = combine(&Losses::critic_flags, row_weight);
  losses.invdyn = combine(&Losses::invdyn, successor_weight);
  losses.ranking_critic = combine(&Losses::ranking_critic, row_weight);
  return losses;
}

void RsDiffuser::UpdateEma(double decay, int64_t step) {
  nn::UpdateEma(*planner_ema_, *planner_, decay, step);
}

void RsDiffuser::SetPlanOptions(const PlanOptions& options) {
  RSD_CHECK(options.candidates >= 1, "candidates per state must be at least 1, got {}",
            options.candidates);
  RSD_CHECK(options.execute >= 1 && options.execute <= options_.horizon,
            "plan.execute (actions run per plan) must lie in [1, horizon = {}], got {}", options_.horizon,
            options.execute);
  CheckPlanProducts(options);
  diffusion::CheckSamplerOptions(options.sampler);
  // Process-wide (nn/packed_linear.h); throws on a CPU with neither AMX-BF16 nor AVX512-BF16.
  nn::SetPlanningProducts(nn::ParseProducts(options.products));
  plan_options_ = options;
  guide_.reset();
  fused_planner_.reset();
  fused_critic_.reset();
  fused_ranking_critic_.reset();
  if (options.fused && nn::FusedDitDenoiser::Supported(*planner_ema_)) fused_planner_.emplace(*planner_ema_);
  if (options.fused && critic::FusedQuantileCritic::Supported(*critic_)) fused_critic_.emplace(*critic_);
  if (options.fused && ranking_critic_ && critic::FusedQuantileCritic::Supported(*ranking_critic_)) {
    fused_ranking_critic_.emplace(*ranking_critic_);
  }
  if (options.risk != "none") {
    const risk::RiskMeasure measure = risk::ParseRisk(options.risk);
    std::optional<double> clean_time;
    if (options_.critic_input == "clean") clean_time = options_.schedule.t_min;
    guide_.emplace(critic_, measure, options.fused, clean_time);
    rank_measure_ = measure;
  } else {
    rank_measure_ = risk::RiskMeasure(risk::RiskKind::kMean, 0.0);
  }
}

void RsDiffuser::SetInferenceSeed(uint64_t seed) {
  inference_generator_ = at::detail::createCPUGenerator(seed);
}

void RsDiffuser::SetRankingModel(std::shared_ptr<RsDiffuser> ranker) {
  if (ranker) {
    RSD_CHECK(ranker.get() != this && !ranker->ranker_, "a ranking model must be another model without a ranker");
    RSD_CHECK(ranker->options_.horizon == options_.horizon && ranker->shape_.obs_dim == shape_.obs_dim,
              "the ranking model plans {} frames of width {}, this model {} of width {}; rank with a model "
              "of the same task and horizon", ranker->options_.horizon + 1, ranker->shape_.obs_dim,
              options_.horizon + 1, shape_.obs_dim);
    RSD_CHECK(ranker->shape_.normalizer.mean() == shape_.normalizer.mean() &&
                  ranker->shape_.normalizer.std() == shape_.normalizer.std(),
              "the ranking model normalizes states differently (trained on another dataset?); rank with a "
              "model trained on the same data");
  }
  ranker_ = std::move(ranker);
}

at::Tensor RsDiffuser::CriticQuantiles(const at::Tensor& normalized_plans) {
  torch::NoGradGuard no_grad;
  if (ranker_) {
    const at::Tensor raw = ranker_->shape_.return_scale.FromUnit(ranker_->CriticQuantiles(normalized_plans));
    return shape_.return_scale.ToUnit(raw);
  }
  const at::Tensor t = torch::full({normalized_plans.size(0)}, options_.schedule.t_min, torch::kFloat32);
  if (ranking_critic_) {
    return fused_ranking_critic_ ? fused_ranking_critic_->Quantiles(normalized_plans, t)
                                 : ranking_critic_->forward(normalized_plans, t);
  }
  return fused_critic_ ? fused_critic_->Quantiles(normalized_plans, t) : critic_->forward(normalized_plans, t);
}

at::Tensor RsDiffuser::NoisedCriticQuantiles(const at::Tensor& normalized_plans, double t) {
  RSD_CHECK(t >= options_.schedule.t_min && t <= 1.0, "the noise time must lie in [t_min = {}, 1], got {}",
            options_.schedule.t_min, t);
  torch::NoGradGuard no_grad;
  const at::Tensor noise = torch::randn(normalized_plans.sizes(), inference_generator_, torch::kFloat32);
  const at::Tensor times = torch::full({normalized_plans.size(0)}, t, torch::kFloat32);
  const at::Tensor x = diffusion::NoiseTo(schedule_, normalized_plans, times, noise);
  return fused_critic_ ? fused_critic_->Quantiles(x, times) : critic_->forward(x, times);
}

PlanResult RsDiffuser::Plan(const at::Tensor& observations) {
  RSD_CHECK(observations.dim() == 2 && observations.size(1) == shape_.obs_dim,
            "planning needs observations [B, {}], got [{}]", shape_.obs_dim,
            fmt::join(observations.sizes(), ", "));
  torch::NoGradGuard no_grad;
  const int64_t b = observations.size(0);
  const int64_t c = plan_options_.candidates;
  const at::Tensor state = shape_.normalizer.Normalize(observations.to(torch::kFloat32));  // [B, D]
  const at::Tensor repeated = state.repeat_interleave(c, 0);                             // [B·C, D]

  // Guidance on x̂_0 (model.critic_input = "clean") needs the denoiser's input Jacobian: the fused
  // path records its forward for a hand-written backward, the LibTorch path re-runs it under autograd.
  const bool needs_vjp = guide_ && guide_->ReadsCleanEstimate();
  at::Tensor last_x, last_t;
  diffusion::Denoiser denoiser = [&](const at::Tensor& x, const at::Tensor& t) {
    if (needs_vjp) {
      last_x = x;
      last_t = t;
    }
    return fused_planner_ ? fused_planner_->Forward(x, t, needs_vjp) : planner_ema_->forward(x, t);
  };
  const diffusion::DenoiserVjp vjp = [&](const at::Tensor& v) {
    if (fused_planner_) return fused_planner_->BackwardInput(v);
    torch::AutoGradMode enable_grad(true);
    const at::Tensor input = last_x.detach().requires_grad_(true);
    const at::Tensor eps = planner_ema_->forward(input, last_t);  // planner_ema_ holds no grads
    return torch::autograd::grad({eps}, {input}, {v})[0];
  };
  // A guided risk at w = 0 would sample unguided plans under a risk label (issue #17): refuse it.
  RSD_CHECK(!guide_ || plan_options_.sampler.guide_scale != 0.0,
            "risk '{}' guides the plans with plan.scale w, but w = 0, so the plans would be unguided; set "
            "plan.scale (rsd eval/plan --scale W, e.g. the presets' 10) or plan with --risk none",
            plan_options_.risk);
  diffusion::SamplerCounts sampler_counts;
  diffusion::SamplerOptions sampler = plan_options_.sampler;
  if (!guide_) sampler.guide_scale = 0.0;
  at::Tensor plans = diffusion::SamplePlans(schedule_, denoiser, repeated, frames(), sampler,
                                            guide_ ? &*guide_ : nullptr, inference_generator_,
                                            &sampler_counts, needs_vjp ? &vjp : nullptr);  // [B·C, H+1, D] normalized

  // Rank candidates by ρ_α of the critic's quantiles on the final plan; keep the best per state.
  at::Tensor quantiles = CriticQuantiles(plans);  // [B·C, N] unit scale
  ++counts_.critic_rank_calls;
  if (c > 1) {
    const at::Tensor rho = rank_measure_.Apply(quantiles).view({b, c});
    const at::Tensor best = rho.argmax(1) + torch::arange(b, torch::kLong) * c;  // [B]
    plans = plans.index_select(0, best);
    quantiles = quantiles.index_select(0, best);
  }
  // Actions for the first K planned transitions in one inverse-dynamics call: rows are
  // (state i, state i + 1) pairs of every plan, i < K.
  const int64_t k = plan_options_.execute;
  const int64_t d = shape_.obs_dim;
  const at::Tensor from = plans.slice(1, 0, k).reshape({b * k, d});
  const at::Tensor to = plans.slice(1, 1, k + 1).reshape({b * k, d});
  const at::Tensor unit_chunk = invdyn_->Predict(from, to, inference_generator_).view({b, k, shape_.act_dim});
  const at::Tensor unit_actions = unit_chunk.select(1, 0);

  PlanResult result;
  result.plans = shape_.normalizer.Unnormalize(plans);
  result.quantiles = shape_.return_scale.FromUnit(quantiles);  // raw return units
  result.rho = rank_measure_.Apply(result.quantiles);
  result.actions = RawActions(unit_actions).clamp(shape_.act_low, shape_.act_high);
  result.action_chunk = RawActions(unit_chunk).clamp(shape_.act_low, shape_.act_high);
  counts_.decisions += b;
  counts_.denoiser_calls += sampler_counts.denoiser_calls;
  counts_.guide_calls += sampler_counts.guide_calls;
  std::vector<double>& rms = counts_.guide_rms_by_step;
  if (rms.size() < sampler_counts.guide_rms_by_step.size()) rms.resize(sampler_counts.guide_rms_by_step.size());
  for (size_t i = 0; i < sampler_counts.guide_rms_by_step.size(); ++i) rms[i] += sampler_counts.guide_rms_by_step[i];
  return result;
}

at::Tensor RsDiffuser::Act(const at::Tensor& observations) { return Plan(observations).actions; }
at::Tensor RsDiffuser::ActChunk(const at::Tensor& observations) { return Plan(observations).action_chunk; }

void RsDiffuser::SaveWeights(const std::filesystem::path& dir) const {
  core::WriteAtomic(dir, [this](const std::filesystem::path& temp) {
    std::filesystem::create_directories(temp);
    WriteModelFile(temp, *this);
  });
}

RsDiffuser RsDiffuser::LoadWeights(const std::filesystem::path& dir) { return ReadModelFile(dir); }

}  // namespace rsd::agents
