#include "rsd/agents/baselines/cql/cql.h"

#include <torch/torch.h>

#include <cmath>

#include "rsd/agents/offline/conservative_penalty.h"
#include "rsd/agents/offline/networks.h"
#include "rsd/core/error.h"

namespace rsd::agents::baselines {
namespace {

using offline::LossLog;
using offline::TransitionBatch;

class Cql : public offline::OfflineAgent {
 public:
  Cql(const offline::AgentSpec& spec, const CqlOptions& o, uint64_t seed)
      : OfflineAgent(spec),
        o_(o),
        generator_(at::detail::createCPUGenerator(seed)),
        penalty_weight_(o.alpha_cql, o.lagrange_gap, o.critic_lr),
        density_(offline::MakePenaltyDensity(spec, o.entropy_in_env_units, o.penalty_uniform_box)) {
    torch::manual_seed(seed);  // network initialisation
    offline::TanhGaussianOptions a{spec.obs_dim, spec.act_dim, o.hidden, o.actor_layers};
    a.log_std_offset = o.log_std_offset;
    a.orthogonal_init = o.orthogonal_init;
    a.xavier_init = o.xavier_init;
    actor_ = offline::TanhGaussianActor(a);
    offline::QNetworkOptions q{spec.obs_dim, spec.act_dim, o.hidden, o.critic_layers, "relu", o.orthogonal_init,
                               o.xavier_init};
    if (o.critic_action_units == "env") {
      q.action_scale = 0.5 * (spec.act_high - spec.act_low);
      q.action_offset = 0.5 * (spec.act_high + spec.act_low);
    }
    for (int k = 0; k < 2; ++k) {
      q_[k] = offline::QNetwork(q);
      q_target_[k] = offline::QNetwork(q);
      offline::HardCopy(*q_target_[k], *q_[k]);
    }
    log_alpha_ = torch::full({1}, std::log(o.alpha_init), torch::requires_grad());
    target_entropy_ = std::isnan(o.target_entropy) ? -static_cast<double>(spec.act_dim) : o.target_entropy;
    actor_opt_ = std::make_unique<torch::optim::Adam>(actor_->parameters(), torch::optim::AdamOptions(o.actor_lr));
    critic_opt_ = std::make_unique<torch::optim::Adam>(offline::JoinParameters(*q_[0], *q_[1]),
                                                       torch::optim::AdamOptions(o.critic_lr));
    alpha_opt_ = std::make_unique<torch::optim::Adam>(std::vector<at::Tensor>{log_alpha_},
                                                      torch::optim::AdamOptions(o.actor_lr));
    scalars_ = std::make_shared<torch::nn::Module>();
    scalars_->register_parameter("log_alpha", log_alpha_);
  }

  LossLog Update(const TransitionBatch& b) override {
    const at::Tensor alpha = log_alpha_.exp().detach();
    // Actor and temperature, from the critics before this step's update (CORL's order).
    // log π in the agent's entropy units (density_.log_density_shift: conservative_penalty.h).
    const auto [a_new, log_pi_unit] = actor_->Sample(b.obs, generator_, b.rows);
    const at::Tensor log_pi = log_pi_unit + density_.log_density_shift;
    at::Tensor actor_loss;
    if (steps_ < o_.bc_steps) {
      actor_loss = (alpha * log_pi - actor_->LogProb(b.obs, b.actions)).mean();
    } else {
      const at::Tensor q_new = torch::min(q_[0]->forward(b.obs, a_new), q_[1]->forward(b.obs, a_new));
      actor_loss = (alpha * log_pi - q_new).mean();
    }
    const at::Tensor alpha_loss = -(log_alpha_ * (log_pi.detach() + target_entropy_)).mean();

    // TD target.
    at::Tensor target;
    {
      torch::NoGradGuard no_grad;
      const auto [a_next, log_pi_next] = actor_->Sample(b.next_obs, generator_, b.rows);
      at::Tensor q_next = torch::min(q_target_[0]->forward(b.next_obs, a_next), q_target_[1]->forward(b.next_obs, a_next));
      if (o_.backup_entropy) q_next = q_next - alpha * (log_pi_next + density_.log_density_shift);
      target = b.rewards + o_.gamma * b.not_done * q_next;  // [B, 1]
    }
    // Conservative penalty: n actions of each kind per state, evaluated at s, importance-weighted.
    const offline::PenaltyActions p = offline::DrawPenaltyActions(*actor_, b.obs, b.next_obs, o_.n_actions, density_,
                                                                     generator_, b.rows);
    at::Tensor td = torch::zeros({});
    at::Tensor gaps[2], q_data[2];
    for (int k = 0; k < 2; ++k) {
      q_data[k] = q_[k]->forward(b.obs, b.actions);
      td = td + torch::mse_loss(q_data[k], target);
      const at::Tensor lse = offline::ImportanceLogSumExp(p, q_[k]->forward(p.states, p.uniform),
                                                          q_[k]->forward(p.states, p.policy),
                                                          q_[k]->forward(p.states, p.policy_next), o_.temperature);
      gaps[k] = (lse - q_data[k]).mean();
    }
    const at::Tensor penalty_0 = penalty_weight_.Term(gaps[0]);
    const at::Tensor critic_loss = td + penalty_0 + penalty_weight_.Term(gaps[1]);

    if (o_.auto_alpha) {
      alpha_opt_->zero_grad();
      alpha_loss.backward();
      AverageGradients(*alpha_opt_);
      alpha_opt_->step();
    }
    actor_opt_->zero_grad();
    actor_loss.backward();
    AverageGradients(*actor_opt_);
    actor_opt_->step();
    critic_opt_->zero_grad();  // drops what the actor loss left on the critics
    critic_loss.backward();
    AverageGradients(*critic_opt_);
    critic_opt_->step();
    penalty_weight_.Step(peers());
    for (int k = 0; k < 2; ++k) offline::PolyakUpdate(*q_target_[k], *q_[k], o_.tau);
    ++steps_;
    return {{"critic_td", td.item<double>()},
            {"cql_gap", 0.5 * (gaps[0].item<double>() + gaps[1].item<double>())},
            {"actor", actor_loss.item<double>()},
            {"alpha", alpha.item<double>()},
            {"alpha_prime", penalty_weight_.LogValue()},
            {"q_data", q_data[0].mean().item<double>()}};
  }

  std::vector<std::pair<std::string, torch::nn::Module*>> Modules() override {
    return {{"actor", actor_.get()}, {"q1", q_[0].get()}, {"q2", q_[1].get()},
            {"q1_target", q_target_[0].get()}, {"q2_target", q_target_[1].get()}, {"scalars", scalars_.get()},
            {"penalty_weight", &penalty_weight_.module()}};
  }
  std::vector<std::pair<std::string, torch::optim::Optimizer*>> Optimizers() override {
    return {{"actor", actor_opt_.get()}, {"critic", critic_opt_.get()}, {"alpha", alpha_opt_.get()},
            {"alpha_prime", &penalty_weight_.optimizer()}};
  }
  at::Generator& generator() override { return generator_; }
  void SetCompletedUpdates(int64_t updates) override { steps_ = updates; }  // the warm-up resumes where it was
  std::string risk() const override { return "mean"; }

  // The greedy critic value of unit actions (tests: Q outside the data's support).
  at::Tensor Q(const at::Tensor& obs, const at::Tensor& unit_actions) {
    torch::NoGradGuard no_grad;
    return torch::min(q_[0]->forward(obs, unit_actions), q_[1]->forward(obs, unit_actions));
  }

 protected:
  at::Tensor ActUnit(const at::Tensor& obs) override { return actor_->Mode(obs); }

 private:
  CqlOptions o_;
  at::Generator generator_;
  offline::TanhGaussianActor actor_{nullptr};
  offline::QNetwork q_[2] = {offline::QNetwork(nullptr), offline::QNetwork(nullptr)};
  offline::QNetwork q_target_[2] = {offline::QNetwork(nullptr), offline::QNetwork(nullptr)};
  offline::PenaltyWeight penalty_weight_;
  offline::PenaltyDensity density_;
  at::Tensor log_alpha_;
  std::shared_ptr<torch::nn::Module> scalars_;
  double target_entropy_ = 0;
  int64_t steps_ = 0;
  std::unique_ptr<torch::optim::Adam> actor_opt_, critic_opt_, alpha_opt_;
};

}  // namespace

CqlOptions ReadCqlOptions(core::Config& c) {
  CqlOptions o;
  o.preset = c.GetString("cql.preset", o.preset);
  RSD_CHECK(o.preset == "codac_repo" || o.preset == "corl", "cql.preset '{}' is unknown; use codac_repo or corl",
            o.preset);
  o.hidden = c.GetInt("cql.hidden", o.hidden);
  o.actor_layers = static_cast<int>(c.GetInt("cql.actor_layers", o.actor_layers));
  o.critic_layers = static_cast<int>(c.GetInt("cql.critic_layers", o.critic_layers));
  o.orthogonal_init = c.GetBool("cql.orthogonal_init", o.orthogonal_init);
  o.xavier_init = c.GetBool("cql.xavier_init", o.xavier_init);
  o.critic_action_units = c.GetString("cql.critic_action_units", o.critic_action_units);
  RSD_CHECK(o.critic_action_units == "unit" || o.critic_action_units == "env",
            "cql.critic_action_units '{}' is unknown; use unit or env", o.critic_action_units);
  RSD_CHECK(!(o.orthogonal_init && o.xavier_init), "cql.orthogonal_init and cql.xavier_init exclude each other");
  o.log_std_offset = c.GetDouble("cql.log_std_offset", o.log_std_offset);
  o.actor_lr = c.GetDouble("cql.actor_lr", o.actor_lr);
  o.critic_lr = c.GetDouble("cql.critic_lr", o.critic_lr);
  o.gamma = c.GetDouble("cql.gamma", o.gamma);
  o.tau = c.GetDouble("cql.tau", o.tau);
  o.n_actions = static_cast<int>(c.GetInt("cql.n_actions", o.n_actions));
  o.entropy_in_env_units = c.GetBool("cql.entropy_in_env_units", o.entropy_in_env_units);
  o.penalty_uniform_box = c.GetString("cql.penalty_uniform_box", o.penalty_uniform_box);
  o.temperature = c.GetDouble("cql.temperature", o.temperature);
  o.alpha_cql = c.GetDouble("cql.alpha_cql", o.alpha_cql);
  o.lagrange_gap = c.GetDouble("cql.lagrange_gap", o.lagrange_gap);
  o.backup_entropy = c.GetBool("cql.backup_entropy", o.backup_entropy);
  o.auto_alpha = c.GetBool("cql.auto_alpha", o.auto_alpha);
  o.alpha_init = c.GetDouble("cql.alpha_init", o.alpha_init);
  o.target_entropy = c.GetDouble("cql.target_entropy", o.target_entropy);
  o.bc_steps = c.GetInt("cql.bc_steps", o.bc_steps);
  RSD_CHECK(o.n_actions >= 1, "cql.n_actions must be at least 1, got {}", o.n_actions);
  offline::CheckPenaltyUniformBox("cql.penalty_uniform_box", o.penalty_uniform_box);
  RSD_CHECK(o.temperature > 0, "cql.temperature must be positive, got {}", o.temperature);
  RSD_CHECK(o.alpha_init > 0, "cql.alpha_init must be positive, got {}", o.alpha_init);
  RSD_CHECK(o.actor_lr > 0 && o.critic_lr > 0, "cql learning rates must be positive");
  return o;
}

std::unique_ptr<offline::OfflineAgent> MakeCql(const offline::AgentSpec& spec, const CqlOptions& options,
                                               uint64_t seed) {
  return std::make_unique<Cql>(spec, options, seed);
}

}  // namespace rsd::agents::baselines
