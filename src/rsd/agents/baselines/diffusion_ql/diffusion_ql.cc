#include "rsd/agents/baselines/diffusion_ql/diffusion_ql.h"

#include <torch/torch.h>

#include "rsd/agents/offline/action_diffusion.h"
#include "rsd/agents/offline/conservative_penalty.h"
#include "rsd/agents/offline/networks.h"
#include "rsd/agents/offline/option_checks.h"
#include "rsd/core/error.h"

namespace rsd::agents::baselines {
namespace {

using offline::LossLog;
using offline::TransitionBatch;

class DiffusionQl : public offline::OfflineAgent {
 public:
  DiffusionQl(const offline::AgentSpec& spec, const DiffusionQlOptions& o, uint64_t seed)
      : OfflineAgent(spec), o_(o), generator_(at::detail::createCPUGenerator(seed)) {
    torch::manual_seed(seed);
    const offline::ActionDiffusionOptions policy{spec.obs_dim, spec.act_dim, o.hidden, 3, o.steps};
    actor_ = offline::ActionDiffusion(policy);
    ema_ = offline::ActionDiffusion(policy);
    offline::HardCopy(*ema_, *actor_);
    const offline::QNetworkOptions q{spec.obs_dim, spec.act_dim, o.hidden, 3, "mish"};
    for (int k = 0; k < 2; ++k) {
      q_[k] = offline::QNetwork(q);
      q_target_[k] = offline::QNetwork(q);
      offline::HardCopy(*q_target_[k], *q_[k]);
    }
    actor_opt_ = std::make_unique<torch::optim::Adam>(actor_->parameters(), torch::optim::AdamOptions(o.actor_lr));
    critic_opt_ = std::make_unique<torch::optim::Adam>(offline::JoinParameters(*q_[0], *q_[1]),
                                                       torch::optim::AdamOptions(o.critic_lr));
    counters_ = std::make_shared<torch::nn::Module>();
    updates_ = counters_->register_buffer("updates", torch::zeros({}, torch::kInt64));
  }

  LossLog Update(const TransitionBatch& b) override {
    // The reference counts steps from 0 and tests the EMA rule before incrementing.
    const int64_t step = updates_.item<int64_t>();
    updates_.fill_(step + 1);

    at::Tensor target;
    {
      torch::NoGradGuard no_grad;
      const at::Tensor a_next = ema_->Sample(b.next_obs, generator_, b.rows);
      const at::Tensor q_next = torch::min(q_target_[0]->forward(b.next_obs, a_next), q_target_[1]->forward(b.next_obs, a_next));
      target = b.rewards + o_.gamma * b.not_done * q_next;
    }
    const at::Tensor critic_loss = torch::mse_loss(q_[0]->forward(b.obs, b.actions), target) +
                                   torch::mse_loss(q_[1]->forward(b.obs, b.actions), target);
    critic_opt_->zero_grad();
    critic_loss.backward();
    AverageGradients(*critic_opt_);
    const double critic_norm = ClipGradients(*critic_opt_);
    critic_opt_->step();

    const at::Tensor bc_loss = actor_->Loss(b.obs, b.actions, generator_, b.rows);
    at::Tensor q_loss = torch::zeros({});
    if (o_.eta > 0) {  // η = 0 is pure behaviour cloning: the chain with gradients would be wasted
      const at::Tensor a_new = actor_->Sample(b.obs, generator_, b.rows);  // gradients through all T steps
      const at::Tensor q1 = q_[0]->forward(b.obs, a_new), q2 = q_[1]->forward(b.obs, a_new);
      // One critic in the numerator, the other's mean |Q| over the whole batch (detached) as the
      // scale (l.150-153).
      const bool first = at::rand({1}, generator_).item<double>() > 0.5;
      q_loss = first ? -q1.mean() / MeanOverRanks(q2.abs().mean().detach())
                     : -q2.mean() / MeanOverRanks(q1.abs().mean().detach());
    }
    const at::Tensor actor_loss = bc_loss + o_.eta * q_loss;
    actor_opt_->zero_grad();
    actor_loss.backward();
    AverageGradients(*actor_opt_);
    const double actor_norm = ClipGradients(*actor_opt_);
    actor_opt_->step();

    if (step % o_.ema_every == 0 && step >= o_.ema_start) offline::PolyakUpdate(*ema_, *actor_, 1.0 - o_.ema_decay);
    for (int k = 0; k < 2; ++k) offline::PolyakUpdate(*q_target_[k], *q_[k], o_.tau);
    return {{"critic", critic_loss.item<double>()}, {"bc", bc_loss.item<double>()}, {"q", q_loss.item<double>()},
            {"critic_grad_norm", critic_norm},       {"actor_grad_norm", actor_norm}};
  }

  std::vector<std::pair<std::string, torch::nn::Module*>> Modules() override {
    return {{"actor", actor_.get()},       {"actor_ema", ema_.get()},           {"q1", q_[0].get()},
            {"q2", q_[1].get()},           {"q1_target", q_target_[0].get()},   {"q2_target", q_target_[1].get()},
            {"counters", counters_.get()}};
  }
  std::vector<std::pair<std::string, torch::optim::Optimizer*>> Optimizers() override {
    return {{"actor", actor_opt_.get()}, {"critic", critic_opt_.get()}};
  }
  at::Generator& generator() override { return generator_; }
  std::string risk() const override { return "mean"; }

 protected:
  // `candidates` samples per state, one kept with probability softmax(min_k Q̄_k / temperature);
  // all states of the batch at once (rows state-major).
  at::Tensor ActUnit(const at::Tensor& obs) override {
    const int64_t batch = obs.size(0), n = o_.candidates;
    if (n == 1) return actor_->Sample(obs, generator_);
    const at::Tensor repeated = obs.repeat_interleave(n, 0);
    const at::Tensor actions = actor_->Sample(repeated, generator_);                   // [B·n, A]
    const at::Tensor q = torch::min(q_target_[0]->forward(repeated, actions), q_target_[1]->forward(repeated, actions));
    const at::Tensor probabilities = torch::softmax(q.view({batch, n}) / o_.temperature, 1);
    const at::Tensor pick = torch::multinomial(probabilities, 1, false, generator_).squeeze(1);  // [B]
    const at::Tensor rows = torch::arange(batch, torch::kLong) * n + pick;
    return actions.index_select(0, rows);
  }

 private:
  // Clips the gradient norm of every parameter the optimizer holds (reference: clip_grad_norm_
  // when gn > 0) and returns the norm before clipping.
  double ClipGradients(torch::optim::Optimizer& optimizer) {
    std::vector<at::Tensor> parameters;
    for (const auto& group : optimizer.param_groups()) {
      for (const at::Tensor& p : group.params()) parameters.push_back(p);
    }
    const double max_norm = o_.grad_norm > 0 ? o_.grad_norm : std::numeric_limits<double>::infinity();
    return torch::nn::utils::clip_grad_norm_(parameters, max_norm);
  }

  DiffusionQlOptions o_;
  at::Generator generator_;
  offline::ActionDiffusion actor_{nullptr}, ema_{nullptr};
  offline::QNetwork q_[2] = {offline::QNetwork{nullptr}, offline::QNetwork{nullptr}};
  offline::QNetwork q_target_[2] = {offline::QNetwork{nullptr}, offline::QNetwork{nullptr}};
  std::shared_ptr<torch::nn::Module> counters_;
  at::Tensor updates_;
  std::unique_ptr<torch::optim::Adam> actor_opt_, critic_opt_;
};

}  // namespace

DiffusionQlOptions ReadDiffusionQlOptions(core::Config& c) {
  DiffusionQlOptions o;
  o.actor_lr = c.GetDouble("dql.actor_lr", o.actor_lr);
  o.critic_lr = c.GetDouble("dql.critic_lr", o.critic_lr);
  o.gamma = c.GetDouble("dql.gamma", o.gamma);
  o.tau = c.GetDouble("dql.tau", o.tau);
  o.eta = c.GetDouble("dql.eta", o.eta);
  o.grad_norm = c.GetDouble("dql.grad_norm", o.grad_norm);
  o.hidden = c.GetInt("dql.hidden", o.hidden);
  o.steps = c.GetInt("dql.steps", o.steps);
  o.ema_decay = c.GetDouble("dql.ema_decay", o.ema_decay);
  o.ema_every = c.GetInt("dql.ema_every", o.ema_every);
  o.ema_start = c.GetInt("dql.ema_start", o.ema_start);
  o.candidates = c.GetInt("dql.candidates", o.candidates);
  o.temperature = c.GetDouble("dql.temperature", o.temperature);
  offline::CheckAtLeastOne({{"dql.hidden", o.hidden}, {"dql.steps", o.steps}, {"dql.ema_every", o.ema_every},
                           {"dql.candidates", o.candidates}});
  RSD_CHECK(o.ema_start >= 0, "dql.ema_start must be ≥ 0, got {}", o.ema_start);
  RSD_CHECK(o.eta >= 0, "dql.eta must be ≥ 0 (0 is pure behaviour cloning), got {}", o.eta);
  RSD_CHECK(o.ema_decay >= 0 && o.ema_decay < 1, "dql.ema_decay must lie in [0, 1), got {}", o.ema_decay);
  RSD_CHECK(o.temperature > 0, "dql.temperature must be > 0, got {}", o.temperature);
  offline::CheckDiscountAndPolyak("dql", o.gamma, o.tau);
  return o;
}

std::unique_ptr<offline::OfflineAgent> MakeDiffusionQl(const offline::AgentSpec& spec, const DiffusionQlOptions& options,
                                                       uint64_t seed) {
  return std::make_unique<DiffusionQl>(spec, options, seed);
}

}  // namespace rsd::agents::baselines
