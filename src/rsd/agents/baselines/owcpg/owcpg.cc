#include "rsd/agents/baselines/owcpg/owcpg.h"

#include <torch/torch.h>

#include "rsd/agents/offline/gaussian_risk.h"
#include "rsd/agents/offline/networks.h"
#include "rsd/core/error.h"
#include "rsd/nn/mlp.h"
#include "rsd/nn/row_draws.h"
#include "rsd/risk/risk_measure.h"

namespace rsd::agents::baselines {
namespace {

using offline::LossLog;
using offline::TransitionBatch;

// π(s, α) = tanh(MLP([s, α])): unit actions.
class RiskConditionedActorImpl : public torch::nn::Module {
 public:
  RiskConditionedActorImpl(int64_t obs_dim, int64_t act_dim, int64_t hidden) {
    net_ = register_module("net", nn::Mlp(nn::MlpOptions{obs_dim + 1, hidden, act_dim, 2, "relu"}));
  }
  at::Tensor forward(const at::Tensor& obs, const at::Tensor& alpha) {
    return torch::tanh(net_->forward(torch::cat({obs, alpha}, 1)));
  }

 private:
  nn::Mlp net_{nullptr};
};
TORCH_MODULE(RiskConditionedActor);

// Z(s, a, α) ~ N(Q, Υ): one trunk, a mean head and a variance head.
class GaussianCriticImpl : public torch::nn::Module {
 public:
  GaussianCriticImpl(int64_t obs_dim, int64_t act_dim, int64_t hidden) {
    net_ = register_module("net", nn::Mlp(nn::MlpOptions{obs_dim + act_dim + 1, hidden, 2, 2, "relu"}));
  }
  // Mean and variance, each [B, 1].
  std::pair<at::Tensor, at::Tensor> forward(const at::Tensor& obs, const at::Tensor& actions, const at::Tensor& alpha) {
    const at::Tensor out = net_->forward(torch::cat({obs, actions, alpha}, 1));
    return {out.slice(1, 0, 1), torch::softplus(out.slice(1, 1, 2)) + 1e-6};
  }

 private:
  nn::Mlp net_{nullptr};
};
TORCH_MODULE(GaussianCritic);

class Owcpg : public offline::OfflineAgent {
 public:
  Owcpg(const offline::AgentSpec& spec, const OwcpgOptions& o, uint64_t seed)
      : OfflineAgent(spec), o_(o), generator_(at::detail::createCPUGenerator(seed)) {
    torch::manual_seed(seed);
    SetRisk(o.risk);
    actor_ = RiskConditionedActor(spec.obs_dim, spec.act_dim, o.hidden);
    actor_target_ = RiskConditionedActor(spec.obs_dim, spec.act_dim, o.hidden);
    offline::HardCopy(*actor_target_, *actor_);
    critic_ = GaussianCritic(spec.obs_dim, spec.act_dim, o.hidden);
    critic_target_ = GaussianCritic(spec.obs_dim, spec.act_dim, o.hidden);
    offline::HardCopy(*critic_target_, *critic_);
    actor_opt_ = std::make_unique<torch::optim::Adam>(actor_->parameters(), torch::optim::AdamOptions(o.actor_lr));
    critic_opt_ = std::make_unique<torch::optim::Adam>(critic_->parameters(), torch::optim::AdamOptions(o.critic_lr));
  }

  LossLog Update(const TransitionBatch& b) override {
    const int64_t batch = b.obs.size(0);
    // One risk level per transition, U(α_min, 1].
    const at::Tensor alpha = 1.0 - (1.0 - o_.alpha_min) * nn::RandRows({batch, 1}, generator_, b.rows);
    at::Tensor q_target, var_target;
    {
      torch::NoGradGuard no_grad;
      const at::Tensor a_next = actor_target_->forward(b.next_obs, alpha);
      const auto [q_next, var_next] = critic_target_->forward(b.next_obs, a_next, alpha);
      const at::Tensor q_here = critic_target_->forward(b.obs, b.actions, alpha).first;
      const at::Tensor g = o_.gamma * b.not_done;
      q_target = b.rewards + g * q_next;
      var_target = b.rewards.pow(2) + 2 * g * b.rewards * q_next + o_.gamma * g * (var_next + q_next.pow(2)) -
                   q_here.pow(2);
    }
    const auto [q, var] = critic_->forward(b.obs, b.actions, alpha);
    const at::Tensor mean_loss = (q - q_target).pow(2).mean();
    const at::Tensor var_loss = o_.critic_loss == "w2" ? (var.sqrt() - var_target.clamp_min(0).sqrt()).pow(2).mean()
                                                       : (var - var_target).pow(2).mean();
    const at::Tensor critic_loss = mean_loss + var_loss;
    critic_opt_->zero_grad();
    critic_loss.backward();
    AverageGradients(*critic_opt_);
    if (o_.grad_clip > 0) torch::nn::utils::clip_grad_norm_(critic_->parameters(), o_.grad_clip);
    critic_opt_->step();

    // Actor: the Gaussian CVaR at each transition's own level, through the updated critic.
    const at::Tensor a = actor_->forward(b.obs, alpha);
    const auto [q_pi, var_pi] = critic_->forward(b.obs, a, alpha);
    const at::Tensor cvar = offline::GaussianCvar(q_pi, var_pi, alpha);
    at::Tensor actor_loss = -cvar.mean();
    if (o_.bc_weight > 0) actor_loss = actor_loss + o_.bc_weight * (a - b.actions).pow(2).sum(1).mean();
    actor_opt_->zero_grad();
    actor_loss.backward();
    AverageGradients(*actor_opt_);
    if (o_.grad_clip > 0) torch::nn::utils::clip_grad_norm_(actor_->parameters(), o_.grad_clip);
    actor_opt_->step();
    offline::PolyakUpdate(*critic_target_, *critic_, o_.tau);
    offline::PolyakUpdate(*actor_target_, *actor_, o_.tau);
    return {{"critic_mean", mean_loss.item<double>()},
            {"critic_var", var_loss.item<double>()},
            {"actor", actor_loss.item<double>()},
            {"cvar", cvar.mean().item<double>()}};
  }

  std::vector<std::pair<std::string, torch::nn::Module*>> Modules() override {
    return {{"actor", actor_.get()}, {"actor_target", actor_target_.get()}, {"critic", critic_.get()},
            {"critic_target", critic_target_.get()}};
  }
  std::vector<std::pair<std::string, torch::optim::Optimizer*>> Optimizers() override {
    return {{"actor", actor_opt_.get()}, {"critic", critic_opt_.get()}};
  }
  at::Generator& generator() override { return generator_; }
  std::string risk() const override { return risk_; }
  bool risk_conditioned() const override { return true; }
  void SetRisk(const std::string& spec) override {
    const risk::RiskMeasure measure = risk::ParseRisk(spec);
    RSD_CHECK(measure.kind() == risk::RiskKind::kCvar || measure.kind() == risk::RiskKind::kMean,
              "OWCPG acts for cvar:α (α in [{}, 1]) or mean (= cvar:1); '{}' is neither", o_.alpha_min, spec);
    const double level = measure.kind() == risk::RiskKind::kCvar ? measure.parameter() : 1.0;
    RSD_CHECK(level >= o_.alpha_min, "OWCPG was trained on levels in [{}, 1]; cvar:{} lies outside", o_.alpha_min, level);
    risk_ = spec;
    eval_alpha_ = level;
  }

 protected:
  at::Tensor ActUnit(const at::Tensor& obs) override {
    return actor_->forward(obs, torch::full({obs.size(0), 1}, eval_alpha_));
  }

 private:
  OwcpgOptions o_;
  at::Generator generator_;
  std::string risk_;
  double eval_alpha_ = 0.1;
  RiskConditionedActor actor_{nullptr}, actor_target_{nullptr};
  GaussianCritic critic_{nullptr}, critic_target_{nullptr};
  std::unique_ptr<torch::optim::Adam> actor_opt_, critic_opt_;
};

}  // namespace

OwcpgOptions ReadOwcpgOptions(core::Config& c) {
  OwcpgOptions o;
  o.hidden = c.GetInt("owcpg.hidden", o.hidden);
  o.actor_lr = c.GetDouble("owcpg.actor_lr", o.actor_lr);
  o.critic_lr = c.GetDouble("owcpg.critic_lr", o.critic_lr);
  o.gamma = c.GetDouble("owcpg.gamma", o.gamma);
  o.tau = c.GetDouble("owcpg.tau", o.tau);
  o.alpha_min = c.GetDouble("owcpg.alpha_min", o.alpha_min);
  o.critic_loss = c.GetString("owcpg.critic_loss", o.critic_loss);
  o.bc_weight = c.GetDouble("owcpg.bc_weight", o.bc_weight);
  o.grad_clip = c.GetDouble("owcpg.grad_clip", o.grad_clip);
  o.risk = c.GetString("owcpg.risk", o.risk);
  RSD_CHECK(o.hidden >= 1, "owcpg.hidden must be at least 1, got {}", o.hidden);
  RSD_CHECK(o.critic_loss == "w2" || o.critic_loss == "moments", "owcpg.critic_loss '{}' is unknown; use w2 or moments",
            o.critic_loss);
  RSD_CHECK(o.alpha_min > 0 && o.alpha_min < 1, "owcpg.alpha_min must lie in (0, 1), got {}", o.alpha_min);
  RSD_CHECK(o.bc_weight >= 0, "owcpg.bc_weight must be 0 (off) or positive, got {}", o.bc_weight);
  RSD_CHECK(o.gamma > 0 && o.gamma <= 1, "owcpg.gamma must lie in (0, 1], got {}", o.gamma);
  risk::ParseRisk(o.risk);
  return o;
}

std::unique_ptr<offline::OfflineAgent> MakeOwcpg(const offline::AgentSpec& spec, const OwcpgOptions& options,
                                                 uint64_t seed) {
  return std::make_unique<Owcpg>(spec, options, seed);
}

}  // namespace rsd::agents::baselines
