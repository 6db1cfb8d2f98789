// BehaviorVae: the BCQ-style conditional VAE over the data's actions that O-RAAC's actor perturbs
// (BASELINES.md §5.1; O-RAAC oraaclib/util/neural_networks/neural_networks.py, after BCQ).
//
//   encoder (s, a) → hidden → hidden → (μ, log σ), latent 2A, log σ clamped to [−4, 15]
//   decoder (s, z) → hidden → hidden → A, tanh (unit actions)
//   loss    MSE(â, a) + ½ · KL(N(μ, σ) ‖ N(0, I)), the KL averaged over latent dims and batch
//   Decode  z ~ N(0, I) clipped to [−½, ½] while training, z = 0 at evaluation
//
// BehaviorVaeStop is the reference's early stop: after `min_steps`, every `check_every` steps the
// loss is recorded; once the spread (max − min) of the last `window` records stays ≤ `spread` for
// `patience` consecutive checks the VAE stops training. Its state lives in buffers, so checkpoints
// and --resume carry it without anything special.
#pragma once

#include <ATen/core/Generator.h>
#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

#include "rsd/core/row_slice.h"

namespace rsd::agents::offline {

struct BehaviorVaeOptions {
  int64_t obs_dim = 1, act_dim = 1;
  int64_t hidden = 750;
  int64_t latent = 0;  // 0: 2 · act_dim (experiments/oraac.py:136)
};

class BehaviorVaeImpl : public torch::nn::Module {
 public:
  explicit BehaviorVaeImpl(const BehaviorVaeOptions& options);
  // The training loss on a batch of (s, a), a in [−1, 1].
  at::Tensor Loss(const at::Tensor& obs, const at::Tensor& actions, at::Generator& generator,
                  const core::RowSlice& rows = {});
  // â(s) with z ~ N(0, I) clipped to [−½, ½] (training) or z = 0 (evaluation, `sample` false).
  at::Tensor Decode(const at::Tensor& obs, bool sample, at::Generator& generator, const core::RowSlice& rows = {});

 private:
  at::Tensor DecodeLatent(const at::Tensor& obs, const at::Tensor& z);
  int64_t latent_;
  torch::nn::Linear e1_{nullptr}, e2_{nullptr}, mean_{nullptr}, log_std_{nullptr};
  torch::nn::Linear d1_{nullptr}, d2_{nullptr}, d3_{nullptr};
};
TORCH_MODULE(BehaviorVae);

struct BehaviorVaeStopOptions {
  int64_t min_steps = 10000, check_every = 100, window = 50, patience = 10;
  double spread = 0.03;
};

class BehaviorVaeStopImpl : public torch::nn::Module {
 public:
  explicit BehaviorVaeStopImpl(const BehaviorVaeStopOptions& options);
  // Records the loss of VAE update number `step` (1-based); true once training should stop.
  bool Record(int64_t step, double loss);
  bool stopped() const;

 private:
  BehaviorVaeStopOptions o_;
  at::Tensor history_, recorded_, calm_checks_, stopped_;
};
TORCH_MODULE(BehaviorVaeStop);

}  // namespace rsd::agents::offline
