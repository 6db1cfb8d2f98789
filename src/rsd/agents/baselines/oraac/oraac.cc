#include "rsd/agents/baselines/oraac/oraac.h"

#include <torch/torch.h>

#include <cmath>

#include "rsd/agents/offline/behavior_vae.h"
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

// O-RAAC's IQN critic (neural_networks.py): state and action trunks, a joint embedding, cosine
// features of τ, their product, one more layer and the output. Hidden weights N(0, 0.1), the
// head U(±3e-4), as the reference initialises them.
class OraacCriticImpl : public torch::nn::Module {
 public:
  OraacCriticImpl(int64_t obs_dim, int64_t act_dim, const OraacOptions& o) : embedding_(o.embedding) {
    fs_ = register_module("f_s", torch::nn::Linear(obs_dim, o.trunk));
    fa_ = register_module("f_a", torch::nn::Linear(act_dim, o.trunk));
    fsa_ = register_module("f_sa", torch::nn::Linear(2 * o.trunk, o.embedding));
    ftau_ = register_module("f_tau", torch::nn::Linear(o.embedding, o.embedding));
    f_ = register_module("f", torch::nn::Linear(o.embedding, o.head));
    out_ = register_module("out", torch::nn::Linear(o.head, 1));
    torch::NoGradGuard no_grad;
    for (torch::nn::Linear* l : {&fs_, &fa_, &fsa_, &ftau_, &f_}) (*l)->weight.normal_(0.0, 0.1);
    out_->weight.uniform_(-3e-4, 3e-4);
    out_->bias.uniform_(-3e-4, 3e-4);
  }
  // obs [B, D], actions [B, A], tau [B, N] → quantiles [B, N].
  at::Tensor forward(const at::Tensor& obs, const at::Tensor& actions, const at::Tensor& tau) {
    const at::Tensor h = torch::relu(fsa_->forward(
        torch::cat({torch::relu(fs_->forward(obs)), torch::relu(fa_->forward(actions))}, 1)));  // [B, E]
    const at::Tensor i = torch::arange(embedding_, tau.options());                             // [E]
    const at::Tensor features = torch::relu(ftau_->forward(torch::cos(M_PI * tau.unsqueeze(-1) * i)));  // [B, N, E]
    const at::Tensor joint = torch::relu(f_->forward(h.unsqueeze(1) * features));              // [B, N, head]
    return out_->forward(joint).squeeze(-1);
  }

 private:
  int64_t embedding_;
  torch::nn::Linear fs_{nullptr}, fa_{nullptr}, fsa_{nullptr}, ftau_{nullptr}, f_{nullptr}, out_{nullptr};
};
TORCH_MODULE(OraacCritic);

class Oraac : public offline::OfflineAgent {
 public:
  Oraac(const offline::AgentSpec& spec, const OraacOptions& o, uint64_t seed)
      : OfflineAgent(spec), o_(o), generator_(at::detail::createCPUGenerator(seed)) {
    torch::manual_seed(seed);
    const risk::RiskMeasure measure = risk::ParseRisk(o.risk);
    RSD_CHECK(measure.kind() == risk::RiskKind::kCvar || measure.kind() == risk::RiskKind::kMean,
              "oraac.risk '{}': O-RAAC here supports cvar:α and mean", o.risk);
    risk_alpha_ = measure.kind() == risk::RiskKind::kCvar ? measure.parameter() : 1.0;
    vae_ = offline::BehaviorVae(offline::BehaviorVaeOptions{spec.obs_dim, spec.act_dim, o.vae_hidden, 0});
    vae_stop_ = offline::BehaviorVaeStop(offline::BehaviorVaeStopOptions{});
    const offline::PerturbationActorOptions actor{spec.obs_dim, spec.act_dim, o.actor_hidden1, o.actor_hidden2, o.lambda};
    actor_ = offline::PerturbationActor(actor);
    actor_target_ = offline::PerturbationActor(actor);
    offline::HardCopy(*actor_target_, *actor_);
    critic_ = OraacCritic(spec.obs_dim, spec.act_dim, o);
    critic_target_ = OraacCritic(spec.obs_dim, spec.act_dim, o);
    offline::HardCopy(*critic_target_, *critic_);
    vae_opt_ = std::make_unique<torch::optim::Adam>(vae_->parameters(), torch::optim::AdamOptions(o.vae_lr));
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

    double vae_loss = 0.0;
    if (!(o_.vae_early_stop && vae_stop_->stopped())) {
      const at::Tensor loss = vae_->Loss(b.obs, b.actions, generator_, b.rows);
      vae_opt_->zero_grad();
      loss.backward();
      AverageGradients(*vae_opt_);
      vae_opt_->step();
      vae_loss = MeanOverRanks(loss.detach()).item<double>();  // the early stop reads the whole batch's loss
      if (o_.vae_early_stop) vae_stop_->Record(step, vae_loss);
    }

    // Critic: one τ vector for the whole batch (ORAAC.py:162-166), fresh τ' for the targets.
    at::Tensor target;
    {
      torch::NoGradGuard no_grad;
      const at::Tensor prior_next = vae_->Decode(b.next_obs, /*sample=*/true, generator_, b.rows);
      const at::Tensor a_next = actor_target_->forward(b.next_obs, prior_next);
      const at::Tensor tau_next = offline::SharedUniformFractions(batch, o_.quantiles, 1.0, generator_);
      target = b.rewards + o_.gamma * b.not_done * critic_target_->forward(b.next_obs, a_next, tau_next);  // [B, N]
    }
    const at::Tensor tau = offline::SharedUniformFractions(batch, o_.quantiles, 1.0, generator_);
    const at::Tensor z = critic_->forward(b.obs, b.actions, tau);
    const at::Tensor critic_loss = offline::QuantileHuberLoss(z, tau, target, at::Tensor(), 1.0);
    critic_opt_->zero_grad();
    critic_loss.backward();
    AverageGradients(*critic_opt_);
    critic_opt_->step();

    if (step % o_.policy_every == 0) {
      // Monte Carlo CVaR_α of the critic at the actor's action: K fractions in U(0, α).
      const at::Tensor prior = vae_->Decode(b.obs, /*sample=*/true, generator_, b.rows).detach();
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
    return {{"critic", critic_loss.item<double>()},
            {"actor", last_actor_loss_.item<double>()},
            {"vae", vae_loss},
            {"vae_stopped", vae_stop_->stopped() ? 1.0 : 0.0}};
  }

  std::vector<std::pair<std::string, torch::nn::Module*>> Modules() override {
    return {{"vae", vae_.get()},         {"vae_stop", vae_stop_.get()},         {"actor", actor_.get()},
            {"actor_target", actor_target_.get()}, {"critic", critic_.get()}, {"critic_target", critic_target_.get()},
            {"counters", counters_.get()}};
  }
  std::vector<std::pair<std::string, torch::optim::Optimizer*>> Optimizers() override {
    return {{"vae", vae_opt_.get()}, {"actor", actor_opt_.get()}, {"critic", critic_opt_.get()}};
  }
  at::Generator& generator() override { return generator_; }
  std::string risk() const override { return o_.risk; }

 protected:
  at::Tensor ActUnit(const at::Tensor& obs) override {
    return actor_->forward(obs, vae_->Decode(obs, /*sample=*/false, generator_));
  }

 private:
  OraacOptions o_;
  at::Generator generator_;
  double risk_alpha_ = 1.0;
  offline::BehaviorVae vae_{nullptr};
  offline::BehaviorVaeStop vae_stop_{nullptr};
  offline::PerturbationActor actor_{nullptr}, actor_target_{nullptr};
  OraacCritic critic_{nullptr}, critic_target_{nullptr};
  std::shared_ptr<torch::nn::Module> counters_;
  at::Tensor updates_, last_actor_loss_;
  std::unique_ptr<torch::optim::Adam> vae_opt_, actor_opt_, critic_opt_;
};

}  // namespace

OraacOptions ReadOraacOptions(core::Config& c) {
  OraacOptions o;
  o.actor_lr = c.GetDouble("oraac.actor_lr", o.actor_lr);
  o.critic_lr = c.GetDouble("oraac.critic_lr", o.critic_lr);
  o.vae_lr = c.GetDouble("oraac.vae_lr", o.vae_lr);
  o.gamma = c.GetDouble("oraac.gamma", o.gamma);
  o.tau = c.GetDouble("oraac.tau", o.tau);
  o.trunk = c.GetInt("oraac.trunk", o.trunk);
  o.embedding = c.GetInt("oraac.embedding", o.embedding);
  o.head = c.GetInt("oraac.head", o.head);
  o.actor_hidden1 = c.GetInt("oraac.actor_hidden1", o.actor_hidden1);
  o.actor_hidden2 = c.GetInt("oraac.actor_hidden2", o.actor_hidden2);
  o.vae_hidden = c.GetInt("oraac.vae_hidden", o.vae_hidden);
  o.quantiles = c.GetInt("oraac.quantiles", o.quantiles);
  o.actor_quantiles = c.GetInt("oraac.actor_quantiles", o.actor_quantiles);
  o.lambda = c.GetDouble("oraac.lambda", o.lambda);
  o.policy_every = c.GetInt("oraac.policy_every", o.policy_every);
  o.risk = c.GetString("oraac.risk", o.risk);
  o.vae_early_stop = c.GetBool("oraac.vae_early_stop", o.vae_early_stop);
  offline::CheckAtLeastOne({{"oraac.trunk", o.trunk}, {"oraac.embedding", o.embedding}, {"oraac.head", o.head},
                           {"oraac.actor_hidden1", o.actor_hidden1}, {"oraac.actor_hidden2", o.actor_hidden2},
                           {"oraac.vae_hidden", o.vae_hidden}, {"oraac.quantiles", o.quantiles},
                           {"oraac.actor_quantiles", o.actor_quantiles}, {"oraac.policy_every", o.policy_every}});
  offline::CheckPerturbationRange("oraac", o.lambda);
  offline::CheckDiscountAndPolyak("oraac", o.gamma, o.tau);
  risk::ParseRisk(o.risk);
  return o;
}

std::unique_ptr<offline::OfflineAgent> MakeOraac(const offline::AgentSpec& spec, const OraacOptions& options,
                                                 uint64_t seed) {
  return std::make_unique<Oraac>(spec, options, seed);
}

}  // namespace rsd::agents::baselines
