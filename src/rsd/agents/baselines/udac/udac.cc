#include "rsd/agents/baselines/udac/udac.h"

#include <torch/torch.h>

#include "rsd/agents/offline/action_diffusion.h"
#include "rsd/agents/offline/networks.h"
#include "rsd/agents/offline/option_checks.h"
#include "rsd/agents/offline/perturbation_actor.h"
#include "rsd/agents/offline/quantile.h"
#include "rsd/core/error.h"
#include "rsd/risk/risk_measure.h"

namespace rsd::agents::baselines {
namespace {

using offline::LossLog;
using offline::TransitionBatch;

class Udac : public offline::OfflineAgent {
 public:
  Udac(const offline::AgentSpec& spec, const UdacOptions& o, uint64_t seed)
      : OfflineAgent(spec), o_(o), generator_(at::detail::createCPUGenerator(seed)) {
    torch::manual_seed(seed);
    const risk::RiskMeasure measure = risk::ParseRisk(o.risk);
    RSD_CHECK(measure.kind() == risk::RiskKind::kCvar || measure.kind() == risk::RiskKind::kMean,
              "udac.risk '{}': UDAC here supports cvar:α and mean", o.risk);
    risk_alpha_ = measure.kind() == risk::RiskKind::kCvar ? measure.parameter() : 1.0;
    behavior_ = offline::ActionDiffusion(
        offline::ActionDiffusionOptions{spec.obs_dim, spec.act_dim, o.diffusion_hidden, 3, o.diffusion_steps});
    const offline::PerturbationActorOptions actor{spec.obs_dim, spec.act_dim, o.actor_hidden1, o.actor_hidden2, o.lambda};
    actor_ = offline::PerturbationActor(actor);
    actor_target_ = offline::PerturbationActor(actor);
    offline::HardCopy(*actor_target_, *actor_);
    offline::QuantileCriticOptions critic{spec.obs_dim, spec.act_dim, o.critic_hidden, "iqn", o.embedding};
    critic_ = offline::QuantileCritic(critic);
    critic_target_ = offline::QuantileCritic(critic);
    offline::HardCopy(*critic_target_, *critic_);
    behavior_opt_ =
        std::make_unique<torch::optim::Adam>(behavior_->parameters(), torch::optim::AdamOptions(o.diffusion_lr));
    actor_opt_ = std::make_unique<torch::optim::Adam>(actor_->parameters(), torch::optim::AdamOptions(o.actor_lr));
    critic_opt_ = std::make_unique<torch::optim::Adam>(critic_->parameters(), torch::optim::AdamOptions(o.critic_lr));
    counters_ = std::make_shared<torch::nn::Module>();
    updates_ = counters_->register_buffer("updates", torch::zeros({}, torch::kInt64));
    last_actor_loss_ = counters_->register_buffer("last_actor_loss", torch::zeros({}, torch::kFloat64));
  }

  LossLog Update(const TransitionBatch& b) override {
    const int64_t step = updates_.item<int64_t>() + 1;
    updates_.fill_(step);
    const int64_t batch = b.obs.size(0);

    const at::Tensor bc_loss = behavior_->Loss(b.obs, b.actions, generator_, b.rows);
    behavior_opt_->zero_grad();
    bc_loss.backward();
    AverageGradients(*behavior_opt_);
    behavior_opt_->step();

    at::Tensor target;
    {
      torch::NoGradGuard no_grad;
      const at::Tensor a_next = actor_target_->forward(b.next_obs, behavior_->Sample(b.next_obs, generator_, b.rows));
      const at::Tensor tau_next = offline::SharedUniformFractions(batch, o_.quantiles, 1.0, generator_);
      target = b.rewards + o_.gamma * b.not_done * critic_target_->forward(b.next_obs, a_next, tau_next);  // [B, N]
    }
    const at::Tensor tau = offline::SharedUniformFractions(batch, o_.quantiles, 1.0, generator_);
    const at::Tensor critic_loss =
        offline::QuantileHuberLoss(critic_->forward(b.obs, b.actions, tau), tau, target, at::Tensor(), 1.0);
    critic_opt_->zero_grad();
    critic_loss.backward();
    AverageGradients(*critic_opt_);
    critic_opt_->step();

    if (step % o_.policy_every == 0) {
      at::Tensor prior;
      {
        torch::NoGradGuard no_grad;
        prior = behavior_->Sample(b.obs, generator_, b.rows);
      }
      const at::Tensor tau_actor = offline::SharedUniformFractions(batch, o_.actor_quantiles, risk_alpha_, generator_);
      const at::Tensor actor_loss = -critic_->forward(b.obs, actor_->forward(b.obs, prior), tau_actor).mean();
      actor_opt_->zero_grad();
      actor_loss.backward();
      AverageGradients(*actor_opt_);
      actor_opt_->step();
      last_actor_loss_.fill_(actor_loss.item<double>());
      offline::PolyakUpdate(*critic_target_, *critic_, o_.tau);
      offline::PolyakUpdate(*actor_target_, *actor_, o_.tau);
    }
    return {{"critic", critic_loss.item<double>()}, {"actor", last_actor_loss_.item<double>()}, {"bc", bc_loss.item<double>()}};
  }

  std::vector<std::pair<std::string, torch::nn::Module*>> Modules() override {
    return {{"behavior", behavior_.get()},       {"actor", actor_.get()},   {"actor_target", actor_target_.get()},
            {"critic", critic_.get()},           {"critic_target", critic_target_.get()}, {"counters", counters_.get()}};
  }
  std::vector<std::pair<std::string, torch::optim::Optimizer*>> Optimizers() override {
    return {{"behavior", behavior_opt_.get()}, {"actor", actor_opt_.get()}, {"critic", critic_opt_.get()}};
  }
  at::Generator& generator() override { return generator_; }
  std::string risk() const override { return o_.risk; }

  UdacDecision Decide(const at::Tensor& obs) {
    torch::NoGradGuard no_grad;
    const at::Tensor prior = behavior_->Sample(obs, generator_);
    return {prior, actor_->forward(obs, prior)};
  }

 protected:
  at::Tensor ActUnit(const at::Tensor& obs) override { return Decide(obs).action; }

 private:
  UdacOptions o_;
  at::Generator generator_;
  double risk_alpha_ = 1.0;
  offline::ActionDiffusion behavior_{nullptr};
  offline::PerturbationActor actor_{nullptr}, actor_target_{nullptr};
  offline::QuantileCritic critic_{nullptr}, critic_target_{nullptr};
  std::shared_ptr<torch::nn::Module> counters_;
  at::Tensor updates_, last_actor_loss_;
  std::unique_ptr<torch::optim::Adam> behavior_opt_, actor_opt_, critic_opt_;
};

}  // namespace

UdacOptions ReadUdacOptions(core::Config& c) {
  UdacOptions o;
  o.diffusion_lr = c.GetDouble("udac.diffusion_lr", o.diffusion_lr);
  o.actor_lr = c.GetDouble("udac.actor_lr", o.actor_lr);
  o.critic_lr = c.GetDouble("udac.critic_lr", o.critic_lr);
  o.gamma = c.GetDouble("udac.gamma", o.gamma);
  o.tau = c.GetDouble("udac.tau", o.tau);
  o.diffusion_hidden = c.GetInt("udac.diffusion_hidden", o.diffusion_hidden);
  o.diffusion_steps = c.GetInt("udac.diffusion_steps", o.diffusion_steps);
  o.actor_hidden1 = c.GetInt("udac.actor_hidden1", o.actor_hidden1);
  o.actor_hidden2 = c.GetInt("udac.actor_hidden2", o.actor_hidden2);
  o.lambda = c.GetDouble("udac.lambda", o.lambda);
  o.critic_hidden = c.GetInt("udac.critic_hidden", o.critic_hidden);
  o.embedding = c.GetInt("udac.embedding", o.embedding);
  o.quantiles = c.GetInt("udac.quantiles", o.quantiles);
  o.actor_quantiles = c.GetInt("udac.actor_quantiles", o.actor_quantiles);
  o.policy_every = c.GetInt("udac.policy_every", o.policy_every);
  o.risk = c.GetString("udac.risk", o.risk);
  offline::CheckAtLeastOne({{"udac.diffusion_hidden", o.diffusion_hidden}, {"udac.diffusion_steps", o.diffusion_steps},
                           {"udac.actor_hidden1", o.actor_hidden1}, {"udac.actor_hidden2", o.actor_hidden2},
                           {"udac.critic_hidden", o.critic_hidden}, {"udac.embedding", o.embedding},
                           {"udac.quantiles", o.quantiles}, {"udac.actor_quantiles", o.actor_quantiles},
                           {"udac.policy_every", o.policy_every}});
  offline::CheckPerturbationRange("udac", o.lambda);
  offline::CheckDiscountAndPolyak("udac", o.gamma, o.tau);
  risk::ParseRisk(o.risk);
  return o;
}

std::unique_ptr<offline::OfflineAgent> MakeUdac(const offline::AgentSpec& spec, const UdacOptions& options, uint64_t seed) {
  return std::make_unique<Udac>(spec, options, seed);
}

UdacDecision UdacDecide(offline::OfflineAgent& agent, const at::Tensor& obs) {
  auto* udac = dynamic_cast<Udac*>(&agent);
  RSD_CHECK(udac != nullptr, "UdacDecide needs a UDAC agent");
  return udac->Decide(obs.to(torch::kFloat32));
}

}  // namespace rsd::agents::baselines
