// Embeddings of scalars (diffusion time) and positions (plan frames).
//
// SinusoidalEmbedding is the Transformer's fixed sin/cos code; FourierEmbedding (CleanDiffuser's
// default for continuous diffusion time) projects t onto random fixed frequencies and passes the
// sin/cos features through a small MLP.
//
//   rsd::nn::FourierEmbedding embed(256);
//   at::Tensor c = embed->forward(t);              // t [B] → c [B, 256]
//   at::Tensor p = rsd::nn::SinusoidalEmbedding(torch::arange(33), 256);   // [33, 256]
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

namespace rsd::nn {

// x [B] → [B, dim]: (sin(x·f_j), cos(x·f_j)) with f_j = 10000^(−j/(dim/2)). dim must be even.
at::Tensor SinusoidalEmbedding(const at::Tensor& x, int64_t dim, double max_period = 10000.0);

class FourierEmbeddingImpl : public torch::nn::Module {
 public:
  // dim must be a multiple of 8; frequencies ~ N(0, scale²), fixed after construction (a buffer,
  // so checkpoints keep them).
  explicit FourierEmbeddingImpl(int64_t dim, double scale = 16.0);
  at::Tensor forward(const at::Tensor& t);  // t [B] → [B, dim]

 private:
  at::Tensor frequencies_;  // [dim / 8]
  torch::nn::Linear fc1_{nullptr}, fc2_{nullptr};
};
TORCH_MODULE(FourierEmbedding);

}  // namespace rsd::nn
