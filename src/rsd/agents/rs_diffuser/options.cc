#include "rsd/agents/rs_diffuser/options.h"

#include <cmath>

#include "rsd/core/error.h"
#include "rsd/nn/packed_linear.h"

namespace rsd::agents {

RsDiffuserOptions ReadRsDiffuserOptions(core::Config& c) {
  RsDiffuserOptions o;
  ModelOptions& m = o.model;
  m.horizon = static_cast<int>(c.GetInt("model.horizon", m.horizon));
  m.planner_d_model = c.GetInt("model.planner_d_model", m.planner_d_model);
  m.planner_depth = c.GetInt("model.planner_depth", m.planner_depth);
  m.planner_heads = c.GetInt("model.planner_heads", m.planner_heads);
  m.critic_d_model = c.GetInt("model.critic_d_model", m.critic_d_model);
  m.critic_depth = c.GetInt("model.critic_depth", m.critic_depth);
  m.critic_input = c.GetString("model.critic_input", m.critic_input);
  RSD_CHECK(m.critic_input == "noisy" || m.critic_input == "clean",
            "model.critic_input must be \"noisy\" (the paper) or \"clean\", got \"{}\"", m.critic_input);
  m.ranking_critic = c.GetString("model.ranking_critic", m.ranking_critic);
  RSD_CHECK(m.ranking_critic == "none" || m.ranking_critic == "clean",
            "model.ranking_critic must be \"none\" (the guiding critic ranks, as in the paper) or \"clean\" "
            "(a second critic trained on clean plans ranks), got \"{}\"", m.ranking_critic);
  m.critic_time_power = c.GetDouble("model.critic_time_power", m.critic_time_power);
  m.critic_risky_head = c.GetDouble("model.critic_risky_head", m.critic_risky_head);
  RSD_CHECK(m.critic_risky_head >= 0.0, "model.critic_risky_head is a loss weight (0 = off), got {}",
            m.critic_risky_head);
  m.critic_heads = c.GetInt("model.critic_heads", m.critic_heads);
  m.quantiles = c.GetInt("model.quantiles", m.quantiles);
  m.monotone_quantiles = c.GetBool("model.monotone_quantiles", m.monotone_quantiles);
  m.kappa = c.GetDouble("model.kappa", m.kappa);
  m.gamma = c.GetDouble("model.gamma", m.gamma);
  m.invdyn.kind = c.GetString("model.invdyn_kind", m.invdyn.kind);
  m.invdyn.hidden = c.GetInt("model.invdyn_hidden", m.invdyn.hidden);
  m.invdyn.hidden_layers = static_cast<int>(c.GetInt("model.invdyn_layers", m.invdyn.hidden_layers));
  m.invdyn.diffusion_steps = static_cast<int>(c.GetInt("model.invdyn_diffusion_steps", m.invdyn.diffusion_steps));
  m.schedule.kind = c.GetString("diffusion.schedule", m.schedule.kind);
  m.schedule.beta_min = c.GetDouble("diffusion.beta_min", m.schedule.beta_min);
  m.schedule.beta_max = c.GetDouble("diffusion.beta_max", m.schedule.beta_max);
  m.schedule.t_min = c.GetDouble("diffusion.t_min", m.schedule.t_min);

  TrainOptions& t = o.train;
  t.steps = c.GetInt("train.steps", t.steps);
  t.batch = c.GetInt("train.batch", t.batch);
  t.lr = c.GetDouble("train.lr", t.lr);
  t.ema_decay = c.GetDouble("train.ema_decay", t.ema_decay);
  t.log_every = c.GetInt("train.log_every", t.log_every);
  t.checkpoint_every = c.GetInt("train.checkpoint_every", t.checkpoint_every);
  t.grad_clip = c.GetDouble("train.grad_clip", t.grad_clip);
  t.seed = static_cast<uint64_t>(c.GetInt("train.seed", static_cast<int64_t>(t.seed)));
  t.threads = static_cast<int>(c.GetInt("train.threads", t.threads));
  t.row_groups = static_cast<int>(c.GetInt("train.row_groups", t.row_groups));
  t.products = c.GetString("train.products", t.products);
  (void)nn::ParseProducts(t.products, "train.products");  // a name check only: the CPU is checked at training
  t.resample_penalties = c.GetBool("train.resample_penalties", t.resample_penalties);
  t.critic_risky_fraction = c.GetDouble("train.critic_risky_fraction", t.critic_risky_fraction);
  RSD_CHECK(t.critic_risky_fraction >= 0.0 && t.critic_risky_fraction <= 1.0,
            "train.critic_risky_fraction must lie in [0, 1] (0 = off), got {}", t.critic_risky_fraction);
  if (c.Has("train.penalty_probability")) t.penalty_probability = c.GetDouble("train.penalty_probability", 0.0);

  PlanOptions& p = o.plan;
  p.sampler.kind = c.GetString("plan.sampler", p.sampler.kind);
  p.sampler.steps = static_cast<int>(c.GetInt("plan.steps", p.sampler.steps));
  p.sampler.eta = c.GetDouble("plan.eta", p.sampler.eta);
  p.sampler.temperature = c.GetDouble("plan.temperature", p.sampler.temperature);
  p.sampler.guide_scale = c.GetDouble("plan.scale", p.sampler.guide_scale);
  p.sampler.clip_x0 = c.GetDouble("plan.clip_x0", p.sampler.clip_x0);
  p.sampler.guide_norm = c.GetString("plan.guide_norm", p.sampler.guide_norm);
  p.risk = c.GetString("plan.risk", p.risk);
  p.candidates = static_cast<int>(c.GetInt("plan.candidates", p.candidates));
  p.execute = static_cast<int>(c.GetInt("plan.execute", p.execute));
  p.fused = c.GetBool("plan.fused", p.fused);
  p.products = c.GetString("plan.products", p.products);

  CheckModelOptions(m, "config");
  RSD_CHECK(t.steps >= 1, "train.steps must be positive, got {}", t.steps);
  RSD_CHECK(t.batch >= 1, "train.batch must be positive, got {}", t.batch);
  RSD_CHECK(t.lr > 0, "train.lr must be positive, got {}", t.lr);
  RSD_CHECK(t.ema_decay >= 0 && t.ema_decay < 1, "train.ema_decay must lie in [0, 1), got {}", t.ema_decay);
  RSD_CHECK(t.log_every >= 1, "train.log_every must be positive, got {}", t.log_every);
  RSD_CHECK(t.checkpoint_every >= 1, "train.checkpoint_every must be positive, got {}", t.checkpoint_every);
  RSD_CHECK(t.threads >= 0, "train.threads must be 0 (every core this process may use) or a positive count, got {}",
            t.threads);
  RSD_CHECK(t.row_groups >= 1 && t.row_groups <= t.batch,
            "train.row_groups must lie in [1, train.batch = {}] (2 balances a step over two cores; 1 is the "
            "arithmetic of runs before session 26), got {}", t.batch, t.row_groups);
  RSD_CHECK(std::isnan(t.penalty_probability) || (t.penalty_probability >= 0 && t.penalty_probability <= 1),
            "train.penalty_probability must lie in [0, 1], got {}", t.penalty_probability);
  RSD_CHECK(p.candidates >= 1, "plan.candidates must be at least 1, got {}", p.candidates);
  CheckPlanProducts(p);
  return o;
}

void CheckPlanProducts(const PlanOptions& p) {
  (void)nn::ParseProducts(p.products, "plan.products");
  RSD_CHECK(p.products == "fp32" || p.fused,
            "plan.products = \"{}\" needs the fused planning path (plan.fused = true, --kernels fused); the LibTorch "
            "modules run FP32 only", p.products);
}

void CheckModelOptions(const ModelOptions& m, const std::string& where) {
  const auto in_range = [&](const char* name, int64_t value, int64_t low, int64_t high) {
    RSD_CHECK(value >= low && value <= high, "{}: model.{} must lie in [{}, {}], got {}", where, name, low, high, value);
  };
  in_range("horizon", m.horizon, 1, 4096);
  in_range("planner_d_model", m.planner_d_model, 1, 16384);
  in_range("planner_depth", m.planner_depth, 1, 128);
  in_range("planner_heads", m.planner_heads, 1, 1024);
  in_range("critic_d_model", m.critic_d_model, 1, 16384);
  in_range("critic_depth", m.critic_depth, 1, 128);
  in_range("critic_heads", m.critic_heads, 1, 1024);
  in_range("quantiles", m.quantiles, 1, 4096);
  in_range("invdyn_hidden", m.invdyn.hidden, 1, 65536);
  in_range("invdyn_layers", m.invdyn.hidden_layers, 0, 64);
  in_range("invdyn_diffusion_steps", m.invdyn.diffusion_steps, 1, 10000);
  RSD_CHECK(m.planner_d_model % m.planner_heads == 0 && m.critic_d_model % m.critic_heads == 0,
            "{}: model.planner_heads and model.critic_heads must divide their d_model ({} / {}, {} / {})", where,
            m.planner_d_model, m.planner_heads, m.critic_d_model, m.critic_heads);
  RSD_CHECK(m.kappa > 0 && std::isfinite(m.kappa), "{}: model.kappa must be positive, got {}", where, m.kappa);
  RSD_CHECK(m.gamma > 0 && m.gamma <= 1, "{}: model.gamma must lie in (0, 1], got {}", where, m.gamma);
  RSD_CHECK(m.critic_risky_head >= 0 && std::isfinite(m.critic_risky_head),
            "{}: model.critic_risky_head must be 0 or positive, got {}", where, m.critic_risky_head);
  RSD_CHECK(m.critic_input == "noisy" || m.critic_input == "clean", "{}: model.critic_input '{}' is unknown; use noisy or clean",
            where, m.critic_input);
  RSD_CHECK(m.critic_time_power >= 0.1 && m.critic_time_power <= 10.0,
            "{}: model.critic_time_power must lie in [0.1, 10] (1 = uniform diffusion times, the default; "
            "> 1 puts more of the critic's batches near t_min), got {}", where, m.critic_time_power);
  RSD_CHECK(m.ranking_critic == "none" || m.ranking_critic == "clean",
            "{}: model.ranking_critic '{}' is unknown; use none or clean", where, m.ranking_critic);
  RSD_CHECK(m.invdyn.kind == "mlp" || m.invdyn.kind == "diffusion", "{}: model.invdyn_kind '{}' is unknown; use mlp or diffusion",
            where, m.invdyn.kind);
  RSD_CHECK(m.schedule.kind == "linear" || m.schedule.kind == "cosine",
            "{}: diffusion.schedule '{}' is unknown; use linear or cosine", where, m.schedule.kind);
  RSD_CHECK(std::isfinite(m.schedule.beta_min) && std::isfinite(m.schedule.beta_max) && m.schedule.beta_min > 0 &&
                m.schedule.beta_max >= m.schedule.beta_min,
            "{}: diffusion.beta_min and diffusion.beta_max must satisfy 0 < beta_min ≤ beta_max, got {} and {}", where,
            m.schedule.beta_min, m.schedule.beta_max);
  RSD_CHECK(m.schedule.t_min > 0 && m.schedule.t_min < 1, "{}: diffusion.t_min must lie in (0, 1), got {}", where,
            m.schedule.t_min);
}

}  // namespace rsd::agents
