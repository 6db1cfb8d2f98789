#include "rsd/nn/ema.h"

#include <torch/torch.h>

#include <algorithm>

#include "rsd/core/error.h"

namespace rsd::nn {

void UpdateEma(torch::nn::Module& shadow, const torch::nn::Module& live, double decay, int64_t step) {
  torch::NoGradGuard no_grad;
  const double d = std::min(decay, (1.0 + static_cast<double>(step)) / (10.0 + static_cast<double>(step)));
  auto shadow_params = shadow.parameters();
  const auto live_params = live.parameters();
  RSD_CHECK(shadow_params.size() == live_params.size(), "EMA model has {} parameters, live model {}",
            shadow_params.size(), live_params.size());
  for (size_t i = 0; i < shadow_params.size(); ++i) {
    shadow_params[i].mul_(d).add_(live_params[i], 1.0 - d);
  }
  auto shadow_buffers = shadow.buffers();
  const auto live_buffers = live.buffers();
  for (size_t i = 0; i < shadow_buffers.size(); ++i) shadow_buffers[i].copy_(live_buffers[i]);
}

void CopyWeights(torch::nn::Module& target, const torch::nn::Module& source) {
  torch::NoGradGuard no_grad;
  auto target_params = target.named_parameters();
  for (const auto& item : source.named_parameters()) {
    at::Tensor* t = target_params.find(item.key());
    RSD_CHECK(t != nullptr, "copying weights: target has no parameter '{}'", item.key());
    t->copy_(item.value());
  }
  auto target_buffers = target.named_buffers();
  for (const auto& item : source.named_buffers()) {
    at::Tensor* t = target_buffers.find(item.key());
    RSD_CHECK(t != nullptr, "copying weights: target has no buffer '{}'", item.key());
    t->copy_(item.value());
  }
}

}  // namespace rsd::nn
