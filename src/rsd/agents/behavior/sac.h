// Sac: online soft actor-critic (Haarnoja et al. 2018) that generates the behaviour datasets —
// twin Q critics with Polyak-averaged targets, a tanh-Gaussian actor, and an automatically tuned
// entropy temperature α (target entropy −act_dim). Risk-neutral, as CODAC's data collector was.
//
//   rsd::agents::Sac sac(obs_dim, act_dim, low, high, options, seed);
//   std::vector<double> a = sac.Act(obs, /*deterministic=*/false);
//   rsd::agents::SacLosses l = sac.Update(buffer.Sample(256, rng));
#pragma once

#include <ATen/core/Generator.h>
#include <ATen/core/Tensor.h>

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "rsd/core/rng.h"

namespace rsd::agents {

struct SacOptions {
  int64_t hidden = 256;
  double lr = 3e-4;
  double gamma = 0.99;
  double tau = 0.005;          // target network Polyak rate
  double initial_alpha = 1.0;  // entropy temperature at the start
  // Entropy the temperature steers the policy towards, in nats of the tanh-squashed action in
  // (−1, 1)^A; NaN means SAC's usual −A (A = action dimensions).
  double target_entropy = std::numeric_limits<double>::quiet_NaN();
  int64_t batch = 256;
};

// The replay buffer: every transition seen, in order (it becomes the offline dataset).
struct ReplayBuffer {
  int obs_dim = 0, act_dim = 0;
  std::vector<float> obs, actions, rewards, next_obs, terminals;
  int64_t size() const { return static_cast<int64_t>(rewards.size()); }
  void Add(const std::vector<double>& o, const std::vector<double>& a, double r,
           const std::vector<double>& next, bool terminal);

  struct Batch {
    at::Tensor obs, actions, rewards, next_obs, terminals;  // [B, ·] float32
  };
  Batch Sample(int64_t batch, core::Rng& rng) const;
};

struct SacLosses {
  double critic = 0, actor = 0, alpha = 0;
};

class Sac {
 public:
  Sac(int obs_dim, int act_dim, double act_low, double act_high, const SacOptions& options, uint64_t seed);
  ~Sac();
  Sac(Sac&&) noexcept;

  // One action for one observation: a sample from π (or its mode when deterministic), in bounds.
  std::vector<double> Act(const std::vector<double>& obs, bool deterministic);
  // A batch of observations [B, obs_dim] → actions [B, act_dim] in bounds.
  at::Tensor ActBatch(const at::Tensor& obs, bool deterministic);
  SacLosses Update(const ReplayBuffer::Batch& batch);
  double alpha() const;

  // The actor's weights as a LibTorch archive (the behaviour policy files rsd ships), and back.
  std::string SaveActor() const;
  void LoadActor(const std::string& archive);

 private:
  struct Nets;
  std::unique_ptr<Nets> nets_;
};

}  // namespace rsd::agents
