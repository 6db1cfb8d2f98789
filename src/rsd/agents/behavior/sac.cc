#include "rsd/agents/behavior/sac.h"

#include <torch/torch.h>

#include <cmath>
#include <sstream>

#include "rsd/core/error.h"
#include "rsd/nn/guard_torch_load.h"
#include "rsd/nn/ema.h"
#include "rsd/nn/mlp.h"

namespace rsd::agents {

void ReplayBuffer::Add(const std::vector<double>& o, const std::vector<double>& a, double r,
                       const std::vector<double>& next, bool terminal) {
  obs.insert(obs.end(), o.begin(), o.end());
  actions.insert(actions.end(), a.begin(), a.end());
  rewards.push_back(static_cast<float>(r));
  next_obs.insert(next_obs.end(), next.begin(), next.end());
  terminals.push_back(terminal ? 1.0F : 0.0F);
}

ReplayBuffer::Batch ReplayBuffer::Sample(int64_t batch, core::Rng& rng) const {
  RSD_CHECK(size() > 0, "cannot sample from an empty replay buffer");
  Batch b;
  b.obs = torch::empty({batch, obs_dim});
  b.actions = torch::empty({batch, act_dim});
  b.rewards = torch::empty({batch, 1});
  b.next_obs = torch::empty({batch, obs_dim});
  b.terminals = torch::empty({batch, 1});
  float *o = b.obs.data_ptr<float>(), *a = b.actions.data_ptr<float>(), *r = b.rewards.data_ptr<float>();
  float *n = b.next_obs.data_ptr<float>(), *t = b.terminals.data_ptr<float>();
  for (int64_t i = 0; i < batch; ++i) {
    const auto j = static_cast<int64_t>(rng.UniformInt(static_cast<uint64_t>(size())));
    std::copy_n(obs.data() + j * obs_dim, obs_dim, o + i * obs_dim);
    std::copy_n(next_obs.data() + j * obs_dim, obs_dim, n + i * obs_dim);
    std::copy_n(actions.data() + j * act_dim, act_dim, a + i * act_dim);
    r[i] = rewards[j];
    t[i] = terminals[j];
  }
  return b;
}

struct Sac::Nets {
  int act_dim;
  double scale, offset;  // a = tanh(u)·scale + offset maps (−1, 1) onto [low, high]
  SacOptions options;
  nn::Mlp actor{nullptr}, q1{nullptr}, q2{nullptr}, q1_target{nullptr}, q2_target{nullptr};
  at::Tensor log_alpha;
  std::unique_ptr<torch::optim::Adam> actor_opt, critic_opt, alpha_opt;
  at::Generator generator;

  // Samples a = tanh(u), u ~ N(μ, σ²) with its log-probability (tanh change of variables).
  std::pair<at::Tensor, at::Tensor> Sample(const at::Tensor& obs, bool deterministic) {
    const std::vector<at::Tensor> out = actor->forward(obs).chunk(2, -1);
    const at::Tensor mean = out[0];
    const at::Tensor log_std = out[1].clamp(-5.0, 2.0);
    const at::Tensor std = log_std.exp();
    const at::Tensor u = deterministic ? mean : mean + std * torch::randn(mean.sizes(), generator, torch::kFloat32);
    const at::Tensor a = torch::tanh(u);
    const at::Tensor log_prob =
        (-0.5 * ((u - mean) / std).pow(2) - log_std - 0.5 * std::log(2 * M_PI)).sum(-1, true) -
        torch::log(1 - a.pow(2) + 1e-6).sum(-1, true);
    return {a, log_prob};
  }
  at::Tensor Q(nn::Mlp& q, const at::Tensor& obs, const at::Tensor& unit_action) {
    return q->forward(torch::cat({obs, unit_action}, -1));
  }
};

Sac::Sac(int obs_dim, int act_dim, double act_low, double act_high, const SacOptions& options,
         uint64_t seed)
    : nets_(std::make_unique<Nets>()) {
  Nets& n = *nets_;
  n.act_dim = act_dim;
  n.scale = 0.5 * (act_high - act_low);
  n.offset = 0.5 * (act_high + act_low);
  n.options = options;
  torch::manual_seed(seed);
  n.generator = at::detail::createCPUGenerator(seed + 1);
  const nn::MlpOptions q_options{obs_dim + act_dim, options.hidden, 1, 2, "relu"};
  n.actor = nn::Mlp(nn::MlpOptions{obs_dim, options.hidden, 2 * act_dim, 2, "relu"});
  n.q1 = nn::Mlp(q_options);
  n.q2 = nn::Mlp(q_options);
  n.q1_target = nn::Mlp(q_options);
  n.q2_target = nn::Mlp(q_options);
  nn::CopyWeights(*n.q1_target, *n.q1);
  nn::CopyWeights(*n.q2_target, *n.q2);
  n.log_alpha = torch::full({1}, std::log(options.initial_alpha)).requires_grad_(true);
  n.actor_opt = std::make_unique<torch::optim::Adam>(n.actor->parameters(), torch::optim::AdamOptions(options.lr));
  std::vector<at::Tensor> critic_params = n.q1->parameters();
  for (const auto& p : n.q2->parameters()) critic_params.push_back(p);
  n.critic_opt = std::make_unique<torch::optim::Adam>(critic_params, torch::optim::AdamOptions(options.lr));
  n.alpha_opt = std::make_unique<torch::optim::Adam>(std::vector<at::Tensor>{n.log_alpha},
                                                     torch::optim::AdamOptions(options.lr));
}

Sac::~Sac() = default;
Sac::Sac(Sac&&) noexcept = default;

double Sac::alpha() const { return nets_->log_alpha.exp().item<double>(); }

std::string Sac::SaveActor() const {
  std::ostringstream out;
  torch::save(nets_->actor, out);
  return out.str();
}

void Sac::LoadActor(const std::string& archive) {
  std::istringstream in(archive);
  nn::GuardTorchLoad("behaviour policy weights do not fit this actor; was it trained for another environment or "
                     "sac.hidden?",
                     [&] { torch::load(nets_->actor, in); });
}

at::Tensor Sac::ActBatch(const at::Tensor& obs, bool deterministic) {
  torch::NoGradGuard no_grad;
  return nets_->Sample(obs.to(torch::kFloat32), deterministic).first * nets_->scale + nets_->offset;
}

std::vector<double> Sac::Act(const std::vector<double>& obs, bool deterministic) {
  const at::Tensor a = ActBatch(torch::tensor(obs).to(torch::kFloat32).unsqueeze(0), deterministic)[0];
  return std::vector<double>(a.data_ptr<float>(), a.data_ptr<float>() + nets_->act_dim);
}

SacLosses Sac::Update(const ReplayBuffer::Batch& b) {
  Nets& n = *nets_;
  const at::Tensor unit_actions = (b.actions - n.offset) / n.scale;
  const double alpha = n.log_alpha.exp().item<double>();
  at::Tensor target;
  {
    // y = r + γ(1 − terminal)(min_j Q'_j(s', a') − α log π(a'|s')), a' ~ π(·|s').
    torch::NoGradGuard no_grad;
    auto [next_a, next_logp] = n.Sample(b.next_obs, false);
    const at::Tensor next_q = torch::min(n.Q(n.q1_target, b.next_obs, next_a), n.Q(n.q2_target, b.next_obs, next_a));
    target = b.rewards + n.options.gamma * (1 - b.terminals) * (next_q - alpha * next_logp);
  }
  const at::Tensor critic_loss = (n.Q(n.q1, b.obs, unit_actions) - target).pow(2).mean() +
                                 (n.Q(n.q2, b.obs, unit_actions) - target).pow(2).mean();
  n.critic_opt->zero_grad();
  critic_loss.backward();
  n.critic_opt->step();

  auto [a, logp] = n.Sample(b.obs, false);
  const at::Tensor q = torch::min(n.Q(n.q1, b.obs, a), n.Q(n.q2, b.obs, a));
  const at::Tensor actor_loss = (alpha * logp - q).mean();
  n.actor_opt->zero_grad();
  actor_loss.backward();
  n.actor_opt->step();

  // J(α) = E[−α (log π(a|s) + H_target)]: α grows while the policy's entropy is below the target.
  const double target_entropy =
      std::isnan(n.options.target_entropy) ? -static_cast<double>(n.act_dim) : n.options.target_entropy;
  const at::Tensor alpha_loss = -(n.log_alpha * (logp.detach() + target_entropy)).mean();
  n.alpha_opt->zero_grad();
  alpha_loss.backward();
  n.alpha_opt->step();

  nn::UpdateEma(*n.q1_target, *n.q1, 1.0 - n.options.tau, 1'000'000'000);
  nn::UpdateEma(*n.q2_target, *n.q2, 1.0 - n.options.tau, 1'000'000'000);
  SacLosses losses{critic_loss.item<double>(), actor_loss.item<double>(), alpha_loss.item<double>()};
  RSD_CHECK(std::isfinite(losses.critic) && std::isfinite(losses.actor),
            "SAC diverged (critic loss {}, actor loss {}); lower sac.lr", losses.critic, losses.actor);
  return losses;
}

}  // namespace rsd::agents
