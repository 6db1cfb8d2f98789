#include "rsd/agents/baselines/codac/codac.h"

#include <torch/torch.h>

#include <cmath>

#include "rsd/agents/offline/conservative_penalty.h"
#include "rsd/agents/offline/networks.h"
#include "rsd/agents/offline/quantile.h"
#include "rsd/core/error.h"
#include "rsd/risk/risk_measure.h"

namespace rsd::agents::baselines {
namespace {

using offline::Fractions;
using offline::LossLog;
using offline::TransitionBatch;

class Codac : public offline::OfflineAgent {
 public:
  Codac(const offline::AgentSpec& spec, const CodacOptions& o, uint64_t seed)
      : OfflineAgent(spec),
        o_(o),
        generator_(at::detail::createCPUGenerator(seed)),
        penalty_weight_(o.min_z_weight, o.lagrange_gap, o.critic_lr),
        density_(offline::MakePenaltyDensity(spec, o.entropy_in_env_units, o.penalty_uniform_box)) {
    torch::manual_seed(seed);
    const risk::RiskMeasure measure = risk::ParseRisk(o.risk);
    RSD_CHECK(measure.kind() == risk::RiskKind::kCvar || measure.kind() == risk::RiskKind::kMean,
              "codac.risk '{}': CODAC supports cvar:α (CODAC-C) and mean (CODAC-N)", o.risk);
    risk_kind_ = measure.kind() == risk::RiskKind::kCvar ? "cvar" : "neutral";
    risk_alpha_ = measure.kind() == risk::RiskKind::kCvar ? measure.parameter() : 1.0;
    offline::TanhGaussianOptions a{spec.obs_dim, spec.act_dim, o.hidden, 2};
    actor_ = offline::TanhGaussianActor(a);
    actor_target_ = offline::TanhGaussianActor(a);
    offline::HardCopy(*actor_target_, *actor_);
    offline::QuantileCriticOptions z{spec.obs_dim, spec.act_dim, o.hidden, o.critic, o.embedding, o.quantiles, true};
    for (int k = 0; k < 2; ++k) {
      z_[k] = offline::QuantileCritic(z);
      z_target_[k] = offline::QuantileCritic(z);
      offline::HardCopy(*z_target_[k], *z_[k]);
    }
    log_alpha_ = torch::full({1}, std::log(o.alpha), torch::requires_grad());
    actor_opt_ = std::make_unique<torch::optim::Adam>(actor_->parameters(), torch::optim::AdamOptions(o.actor_lr));
    critic_opt_ = std::make_unique<torch::optim::Adam>(offline::JoinParameters(*z_[0], *z_[1]),
                                                       torch::optim::AdamOptions(o.critic_lr));
    alpha_opt_ = std::make_unique<torch::optim::Adam>(std::vector<at::Tensor>{log_alpha_},
                                                      torch::optim::AdamOptions(o.actor_lr));
    scalars_ = std::make_shared<torch::nn::Module>();
    scalars_->register_parameter("log_alpha", log_alpha_);
  }

  LossLog Update(const TransitionBatch& b) override {
    const int64_t batch = b.obs.size(0);
    const at::Tensor alpha = log_alpha_.exp().detach();
    // Distributional TD target y [B, N'] with the fractions' masses p' as weights.
    const Fractions next = Draw(batch, b.rows);
    at::Tensor target;
    {
      torch::NoGradGuard no_grad;
      offline::TanhGaussianActor& policy = o_.target_policy ? actor_target_ : actor_;
      const auto [a_next, log_pi_next] = policy->Sample(b.next_obs, generator_, b.rows);
      const at::Tensor z_next = torch::min(z_target_[0]->forward(b.next_obs, a_next, next.tau),
                                           z_target_[1]->forward(b.next_obs, a_next, next.tau));
      // log π in the agent's entropy units (density_.log_density_shift: conservative_penalty.h).
      const at::Tensor entropy_term = alpha * (log_pi_next + density_.log_density_shift);
      target = b.rewards + o_.gamma * b.not_done * (z_next - entropy_term);  // [B, N']
    }
    const Fractions f = Draw(batch, b.rows);
    // One random quantile index per batch for the penalty (codac.py:238).
    const int64_t m = torch::randint(0, o_.quantiles, {1}, generator_, torch::kInt64).item<int64_t>();
    const offline::PenaltyActions p = offline::DrawPenaltyActions(*actor_, b.obs, b.next_obs, o_.n_actions, density_,
                                                                     generator_, b.rows);
    const at::Tensor f_rep = f.tau.repeat_interleave(o_.n_actions, 0);  // [B·n, N]
    at::Tensor td = torch::zeros({}), gaps[2];
    for (int k = 0; k < 2; ++k) {
      const at::Tensor z = z_[k]->forward(b.obs, b.actions, f.tau);  // [B, N]
      td = td + offline::QuantileHuberLoss(z, f.tau, target, next.weight, 1.0);
      const at::Tensor lse = offline::ImportanceLogSumExp(p, QuantileAt(k, p.states, p.uniform, f_rep, m),
                                                          QuantileAt(k, p.states, p.policy, f_rep, m),
                                                          QuantileAt(k, p.states, p.policy_next, f_rep, m), 1.0);
      gaps[k] = lse.mean() - z.mean();
    }
    at::Tensor critic_loss = td;
    for (const at::Tensor& gap : gaps) critic_loss = critic_loss + penalty_weight_.Term(gap);
    critic_opt_->zero_grad();
    critic_loss.backward();
    AverageGradients(*critic_opt_);
    critic_opt_->step();
    penalty_weight_.Step(peers());

    // Actor on the updated critics, with fresh fractions (codac.py:293-315, version 2).
    const Fractions fa = Draw(batch, b.rows);
    const at::Tensor w = offline::DistortionWeights(fa.tau, risk_kind_, risk_alpha_, o_.risk_weight_clamp) * fa.weight;
    const auto [a_new, log_pi_unit] = actor_->Sample(b.obs, generator_, b.rows);
    const at::Tensor log_pi = log_pi_unit + density_.log_density_shift;
    const at::Tensor q1 = (w * z_[0]->forward(b.obs, a_new, fa.tau)).sum(1, true);
    const at::Tensor q2 = (w * z_[1]->forward(b.obs, a_new, fa.tau)).sum(1, true);
    const at::Tensor actor_loss = (alpha * log_pi - torch::min(q1, q2)).mean();
    actor_opt_->zero_grad();
    actor_loss.backward();
    AverageGradients(*actor_opt_);
    actor_opt_->step();
    if (o_.auto_alpha) {
      const at::Tensor alpha_loss = -(log_alpha_ * (log_pi.detach() + o_.target_entropy)).mean();
      alpha_opt_->zero_grad();
      alpha_loss.backward();
      AverageGradients(*alpha_opt_);
      alpha_opt_->step();
    }
    for (int k = 0; k < 2; ++k) offline::PolyakUpdate(*z_target_[k], *z_[k], o_.tau);
    offline::PolyakUpdate(*actor_target_, *actor_, o_.tau);
    return {{"critic_td", td.item<double>()},
            {"cql_gap", 0.5 * (gaps[0].item<double>() + gaps[1].item<double>())},
            {"actor", actor_loss.item<double>()},
            {"alpha", alpha.item<double>()},
            {"alpha_prime", penalty_weight_.LogValue()}};
  }

  std::vector<std::pair<std::string, torch::nn::Module*>> Modules() override {
    return {{"actor", actor_.get()},      {"actor_target", actor_target_.get()}, {"z1", z_[0].get()},
            {"z2", z_[1].get()},          {"z1_target", z_target_[0].get()},     {"z2_target", z_target_[1].get()},
            {"scalars", scalars_.get()},    {"penalty_weight", &penalty_weight_.module()}};
  }
  std::vector<std::pair<std::string, torch::optim::Optimizer*>> Optimizers() override {
    return {{"actor", actor_opt_.get()}, {"critic", critic_opt_.get()}, {"alpha", alpha_opt_.get()},
            {"alpha_prime", &penalty_weight_.optimizer()}};
  }
  at::Generator& generator() override { return generator_; }
  std::string risk() const override { return o_.risk; }

 protected:
  at::Tensor ActUnit(const at::Tensor& obs) override { return actor_->Mode(obs); }

 private:
  Fractions Draw(int64_t batch, const core::RowSlice& rows) {
    return o_.critic == "qr" ? offline::MidpointFractions(batch, o_.quantiles)
                             : offline::IqnFractions(batch, o_.quantiles, generator_, rows);
  }
  // Z_k(s, a; τ̂_m) [B·n, 1] for each row's own fraction m: the IQN critic reads one fraction, the
  // QR head predicts all N at once and we keep column m.
  at::Tensor QuantileAt(int k, const at::Tensor& s, const at::Tensor& a, const at::Tensor& tau, int64_t m) {
    if (o_.critic == "qr") return z_[k]->forward(s, a, tau).slice(1, m, m + 1);
    return z_[k]->forward(s, a, tau.slice(1, m, m + 1).contiguous());
  }

  CodacOptions o_;
  at::Generator generator_;
  std::string risk_kind_;
  double risk_alpha_ = 1.0;
  offline::TanhGaussianActor actor_{nullptr}, actor_target_{nullptr};
  offline::QuantileCritic z_[2] = {offline::QuantileCritic(nullptr), offline::QuantileCritic(nullptr)};
  offline::QuantileCritic z_target_[2] = {offline::QuantileCritic(nullptr), offline::QuantileCritic(nullptr)};
  offline::PenaltyWeight penalty_weight_;
  offline::PenaltyDensity density_;
  at::Tensor log_alpha_;
  std::shared_ptr<torch::nn::Module> scalars_;
  std::unique_ptr<torch::optim::Adam> actor_opt_, critic_opt_, alpha_opt_;
};

}  // namespace

CodacOptions ReadCodacOptions(core::Config& c) {
  CodacOptions o;
  o.hidden = c.GetInt("codac.hidden", o.hidden);
  o.actor_lr = c.GetDouble("codac.actor_lr", o.actor_lr);
  o.critic_lr = c.GetDouble("codac.critic_lr", o.critic_lr);
  o.gamma = c.GetDouble("codac.gamma", o.gamma);
  o.tau = c.GetDouble("codac.tau", o.tau);
  o.quantiles = c.GetInt("codac.quantiles", o.quantiles);
  o.embedding = c.GetInt("codac.embedding", o.embedding);
  o.critic = c.GetString("codac.critic", o.critic);
  o.n_actions = static_cast<int>(c.GetInt("codac.n_actions", o.n_actions));
  o.entropy_in_env_units = c.GetBool("codac.entropy_in_env_units", o.entropy_in_env_units);
  o.penalty_uniform_box = c.GetString("codac.penalty_uniform_box", o.penalty_uniform_box);
  o.min_z_weight = c.GetDouble("codac.min_z_weight", o.min_z_weight);
  o.lagrange_gap = c.GetDouble("codac.lagrange_gap", o.lagrange_gap);
  o.alpha = c.GetDouble("codac.alpha", o.alpha);
  o.auto_alpha = c.GetBool("codac.auto_alpha", o.auto_alpha);
  o.target_entropy = c.GetDouble("codac.target_entropy", o.target_entropy);
  o.risk = c.GetString("codac.risk", o.risk);
  o.risk_weight_clamp = c.GetDouble("codac.risk_weight_clamp", o.risk_weight_clamp);
  o.target_policy = c.GetBool("codac.target_policy", o.target_policy);
  RSD_CHECK(o.critic == "iqn" || o.critic == "qr", "codac.critic '{}' is unknown; use iqn or qr", o.critic);
  offline::CheckPenaltyUniformBox("codac.penalty_uniform_box", o.penalty_uniform_box);
  RSD_CHECK(o.quantiles >= 1 && o.embedding >= 1 && o.n_actions >= 1,
            "codac.quantiles, codac.embedding and codac.n_actions must be at least 1");
  RSD_CHECK(o.alpha > 0, "codac.alpha must be positive, got {}", o.alpha);
  risk::ParseRisk(o.risk);
  return o;
}

std::unique_ptr<offline::OfflineAgent> MakeCodac(const offline::AgentSpec& spec, const CodacOptions& options,
                                                 uint64_t seed) {
  return std::make_unique<Codac>(spec, options, seed);
}

}  // namespace rsd::agents::baselines
