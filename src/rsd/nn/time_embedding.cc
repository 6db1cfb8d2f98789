#include "rsd/nn/time_embedding.h"

#include <torch/torch.h>

#include <cmath>

#include "rsd/core/error.h"

namespace rsd::nn {

at::Tensor SinusoidalEmbedding(const at::Tensor& x, int64_t dim, double max_period) {
  RSD_CHECK(dim % 2 == 0, "sinusoidal embedding width must be even, got {}", dim);
  const int64_t half = dim / 2;
  // Integer positions embed in float32; floating inputs keep their precision (float64 in tests).
  const auto dtype = x.is_floating_point() ? x.scalar_type() : torch::kFloat32;
  const at::Tensor freqs =
      torch::exp(-std::log(max_period) * torch::arange(half, x.options().dtype(dtype)) / half);
  const at::Tensor args = x.to(dtype).unsqueeze(-1) * freqs;  // [B, half]
  return torch::cat({torch::sin(args), torch::cos(args)}, -1);
}

FourierEmbeddingImpl::FourierEmbeddingImpl(int64_t dim, double scale) {
  RSD_CHECK(dim % 8 == 0, "Fourier time embedding width must be a multiple of 8, got {}", dim);
  frequencies_ = register_buffer("frequencies", torch::randn({dim / 8}) * scale);
  fc1_ = register_module("fc1", torch::nn::Linear(dim / 4, dim));
  fc2_ = register_module("fc2", torch::nn::Linear(dim, dim));
}

at::Tensor FourierEmbeddingImpl::forward(const at::Tensor& t) {
  const at::Tensor args = t.unsqueeze(-1) * (2.0 * M_PI) * frequencies_;  // [B, dim/8]
  const at::Tensor features = torch::cat({torch::cos(args), torch::sin(args)}, -1);  // [B, dim/4]
  return fc2_->forward(torch::mish(fc1_->forward(features)));
}

}  // namespace rsd::nn
