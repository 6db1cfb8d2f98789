#include "rsd/dynamics/inverse_dynamics.h"

#include <torch/torch.h>

#include <cmath>

#include "rsd/core/error.h"
#include "rsd/nn/mlp.h"
#include "rsd/nn/row_draws.h"
#include "rsd/nn/time_embedding.h"

namespace rsd::dynamics {
namespace {

at::Tensor MaskedMean(const at::Tensor& per_sample, const at::Tensor& mask) {
  return (per_sample * mask).sum() / mask.sum().clamp_min(1.0);
}

// Eq. 5: ‖a − f_ψ(s, s')‖² with a tanh-bounded MLP.
class MlpInverseDynamics : public InverseDynamics {
 public:
  MlpInverseDynamics(const InverseDynamicsOptions& o, int64_t obs_dim, int64_t act_dim)
      : net_(nn::MlpOptions{2 * obs_dim, o.hidden, act_dim, o.hidden_layers, "mish"}) {}

  at::Tensor Loss(const at::Tensor& s, const at::Tensor& s_next, const at::Tensor& action,
                  const at::Tensor& mask, at::Generator& /*generator*/, const core::RowSlice& /*rows*/) override {
    const at::Tensor predicted = torch::tanh(net_->forward(torch::cat({s, s_next}, -1)));
    return MaskedMean((predicted - action).pow(2).mean(-1), mask);
  }
  at::Tensor Predict(const at::Tensor& s, const at::Tensor& s_next, at::Generator& /*generator*/) override {
    return torch::tanh(net_->forward(torch::cat({s, s_next}, -1)));
  }
  std::shared_ptr<torch::nn::Module> module() override { return net_.ptr(); }

 private:
  nn::Mlp net_;
};

// A discrete DDPM over actions: K steps with ᾱ_k from a linear β ∈ [1e-4, 0.1]·(10/K) grid,
// ε-prediction from (a_k, s, s', k), ancestral sampling with x̂_0 clipped to [−1, 1].
class DenoiserNet : public torch::nn::Module {
 public:
  DenoiserNet(int64_t obs_dim, int64_t act_dim, const InverseDynamicsOptions& o)
      : time_dim_(32),
        net_(register_module("net", nn::Mlp(nn::MlpOptions{act_dim + 2 * obs_dim + 32, o.hidden,
                                                            act_dim, o.hidden_layers, "mish"}))) {}
  at::Tensor forward(const at::Tensor& a, const at::Tensor& cond, const at::Tensor& k) {
    return net_->forward(torch::cat({a, cond, nn::SinusoidalEmbedding(k, time_dim_)}, -1));
  }

 private:
  int64_t time_dim_;
  nn::Mlp net_;
};

class DiffusionInverseDynamics : public InverseDynamics {
 public:
  DiffusionInverseDynamics(const InverseDynamicsOptions& o, int64_t obs_dim, int64_t act_dim)
      : steps_(o.diffusion_steps),
        act_dim_(act_dim),
        net_(std::make_shared<DenoiserNet>(obs_dim, act_dim, o)) {
    // The schedule ends near pure noise (ᾱ_K ≈ 0.006), matching the N(0, I) Predict starts from.
    // (Until issue #17 a linear β from 1e-4 to 0.1 left ᾱ_K ≈ 0.6: trained on a_K that still held
    // 77 % of the action, sampled from noise that held none.)
    alpha_bar_ = InverseDynamicsAlphaBars(steps_);
  }

  at::Tensor Loss(const at::Tensor& s, const at::Tensor& s_next, const at::Tensor& action,
                  const at::Tensor& mask, at::Generator& generator, const core::RowSlice& rows) override {
    const int64_t b = action.size(0);
    const at::Tensor k = nn::RandintRows(1, steps_ + 1, b, generator, rows);
    const at::Tensor ab = torch::tensor(alpha_bar_, torch::kFloat64).to(torch::kFloat32).index({k}).unsqueeze(1);
    const at::Tensor noise = nn::RandnRows({b, action.size(1)}, generator, rows);
    const at::Tensor a_k = ab.sqrt() * action + (1 - ab).sqrt() * noise;
    const at::Tensor predicted = net_->forward(a_k, torch::cat({s, s_next}, -1), k.to(torch::kFloat32));
    return MaskedMean((predicted - noise).pow(2).mean(-1), mask);
  }

  at::Tensor Predict(const at::Tensor& s, const at::Tensor& s_next, at::Generator& generator) override {
    torch::NoGradGuard no_grad;
    const at::Tensor cond = torch::cat({s, s_next}, -1);
    const int64_t b = s.size(0);
    at::Tensor a = torch::randn({b, act_dim_}, generator, torch::kFloat32);
    for (int k = steps_; k >= 1; --k) {
      const double ab = alpha_bar_[k], ab_prev = alpha_bar_[k - 1];
      const double alpha = ab / ab_prev, beta = 1.0 - alpha;
      const at::Tensor eps = net_->forward(a, cond, torch::full({b}, static_cast<float>(k)));
      const at::Tensor x0 = ((a - std::sqrt(1 - ab) * eps) / std::sqrt(ab)).clamp(-1.0, 1.0);
      // Posterior mean of q(a_{k−1} | a_k, x̂_0) and its variance β·(1−ᾱ_{k−1})/(1−ᾱ_k).
      a = (std::sqrt(ab_prev) * beta / (1 - ab)) * x0 + (std::sqrt(alpha) * (1 - ab_prev) / (1 - ab)) * a;
      if (k > 1) a = a + std::sqrt(beta * (1 - ab_prev) / (1 - ab)) * torch::randn(a.sizes(), generator, torch::kFloat32);
    }
    return a.clamp(-1.0, 1.0);
  }
  std::shared_ptr<torch::nn::Module> module() override { return net_; }

 private:
  int steps_;
  int64_t act_dim_;
  std::shared_ptr<DenoiserNet> net_;
  std::vector<double> alpha_bar_;  // ᾱ_0 = 1, ᾱ_1 … ᾱ_K
};

}  // namespace

std::vector<double> InverseDynamicsAlphaBars(int steps) {
  RSD_CHECK(steps >= 1, "inverse-dynamics diffusion needs at least 1 step, got {}", steps);
  constexpr double kBetaMin = 0.1, kBetaMax = 10.0;
  std::vector<double> alpha_bar{1.0};
  const double k_total = steps;
  for (int k = 1; k <= steps; ++k) {
    const double alpha = std::exp(-kBetaMin / k_total - 0.5 * (kBetaMax - kBetaMin) * (2.0 * k - 1.0) / (k_total * k_total));
    alpha_bar.push_back(alpha_bar.back() * alpha);
  }
  return alpha_bar;
}

std::unique_ptr<InverseDynamics> MakeInverseDynamics(const InverseDynamicsOptions& options,
                                                     int64_t obs_dim, int64_t act_dim) {
  if (options.kind == "mlp") return std::make_unique<MlpInverseDynamics>(options, obs_dim, act_dim);
  if (options.kind == "diffusion") {
    return std::make_unique<DiffusionInverseDynamics>(options, obs_dim, act_dim);
  }
  RSD_FAIL("inverse dynamics kind '{}' is unknown; use mlp or diffusion", options.kind);
}

}  // namespace rsd::dynamics
