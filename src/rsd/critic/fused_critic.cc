#include "rsd/critic/fused_critic.h"

#include <torch/torch.h>

#include <algorithm>
#include <numeric>

#include "rsd/core/error.h"

namespace rsd::critic {

bool FusedQuantileCritic::Supported(const QuantileCriticImpl& critic) {
  return nn::HasDirectSgemm() && nn::AllFloat32Cpu(critic);
}

FusedQuantileCritic::FusedQuantileCritic(const QuantileCriticImpl& critic)
    : monotone_(critic.options().monotone), quantiles_(critic.options().quantiles), trunk_(*critic.trunk()) {
  // The head is an Mlp with mish between its layers, registered as head.fc0 … head.fcL.
  const auto parameters = critic.named_parameters(true);
  for (int i = 0; parameters.find(fmt::format("head.fc{}.weight", i)) != nullptr; ++i) {
    head_.emplace_back(nn::BindLinear(critic, fmt::format("head.fc{}", i)));
  }
  const int64_t d = trunk_.options().d_model;
  RSD_CHECK(head_.size() >= 2 && head_.front().in() == 2 * d && head_.back().out() == quantiles_,
            "fused critic: expected a head from [pooled frames, time embedding] (2·{}) to {} quantiles", d,
            quantiles_);
  head_inputs_.resize(head_.size());
  head_pre_.resize(head_.size() - 1);
}

void FusedQuantileCritic::Forward(const at::Tensor& x, const at::Tensor& t, nn::DitTape* tape) {
  const nn::DitOptions& o = trunk_.options();
  RSD_CHECK(x.dim() == 3 && x.size(1) == o.frames && x.size(2) == o.in_dim && t.dim() == 1 &&
                t.size(0) == x.size(0),
            "fused critic expects x [B, {}, {}] and t [B], got [{}] and [{}]", o.frames, o.in_dim,
            fmt::join(x.sizes(), ", "), fmt::join(t.sizes(), ", "));
  const at::Tensor xc = x.to(torch::kFloat32).contiguous();
  const at::Tensor tc = t.to(torch::kFloat32).contiguous();
  batch_ = x.size(0);
  const int64_t d = o.d_model, frames = o.frames, rows = batch_ * frames;
  nn::ReserveFloats(h_, rows * d);
  nn::ReserveFloats(c_, batch_ * d);
  trunk_.Forward(xc.data_ptr<float>(), tc.data_ptr<float>(), batch_, h_.data(), c_.data(), tape);

  // Head input: [mean over frames of h, c] (QuantileCriticImpl::forward).
  std::vector<float>& pooled = head_inputs_[0];
  nn::ReserveFloats(pooled, batch_ * 2 * d);
  const float inv_frames = 1.0F / static_cast<float>(frames);
  for (int64_t b = 0; b < batch_; ++b) {
    float* out = pooled.data() + b * 2 * d;
    std::fill(out, out + d, 0.0F);
    for (int64_t f = 0; f < frames; ++f) {
      const float* row = h_.data() + (b * frames + f) * d;
      for (int64_t j = 0; j < d; ++j) out[j] += row[j];
    }
    for (int64_t j = 0; j < d; ++j) out[j] *= inv_frames;
    std::copy(c_.data() + b * d, c_.data() + (b + 1) * d, out + d);
  }
  for (size_t i = 0; i + 1 < head_.size(); ++i) {
    nn::ReserveFloats(head_pre_[i], batch_ * head_[i].out());
    nn::ReserveFloats(head_inputs_[i + 1], batch_ * head_[i].out());
    head_[i].Forward(head_inputs_[i].data(), batch_, head_pre_[i].data());
    nn::MishInto(head_pre_[i].data(), head_inputs_[i + 1].data(), batch_ * head_[i].out());
  }
  nn::ReserveFloats(raw_, batch_ * quantiles_);
  head_.back().Forward(head_inputs_.back().data(), batch_, raw_.data());

  // Ranks: z = sort(raw) per plan when monotone (the gradient of a sort is the permutation).
  order_.resize(static_cast<size_t>(batch_ * quantiles_));
  for (int64_t b = 0; b < batch_; ++b) {
    int64_t* order = order_.data() + b * quantiles_;
    std::iota(order, order + quantiles_, int64_t{0});
    if (monotone_) {
      const float* raw = raw_.data() + b * quantiles_;
      std::sort(order, order + quantiles_, [raw](int64_t i, int64_t j) { return raw[i] < raw[j]; });
    }
  }
}

at::Tensor FusedQuantileCritic::Quantiles(const at::Tensor& x, const at::Tensor& t) {
  Forward(x, t, nullptr);
  at::Tensor z = torch::empty({batch_, quantiles_}, torch::kFloat32);
  float* out = z.data_ptr<float>();
  for (int64_t i = 0; i < batch_ * quantiles_; ++i) out[i] = raw_[(i / quantiles_) * quantiles_ + order_[i]];
  return z;
}

at::Tensor FusedQuantileCritic::WeightedGradient(const at::Tensor& x, const at::Tensor& t,
                                                 const std::vector<double>& weights, at::Tensor* objective) {
  RSD_CHECK(static_cast<int64_t>(weights.size()) == quantiles_, "fused critic: {} risk weights for {} quantiles",
            weights.size(), quantiles_);
  Forward(x, t, &tape_);
  const nn::DitOptions& o = trunk_.options();
  const int64_t d = o.d_model, frames = o.frames, rows = batch_ * frames;

  // ∂ρ/∂raw: the weight of each rank lands on the head output that holds that rank.
  nn::ReserveFloats(grad_raw_, batch_ * quantiles_);
  if (objective != nullptr) *objective = torch::empty({batch_}, torch::kFloat32);
  for (int64_t b = 0; b < batch_; ++b) {
    double rho = 0.0;
    for (int64_t i = 0; i < quantiles_; ++i) {
      const int64_t holder = b * quantiles_ + order_[b * quantiles_ + i];
      grad_raw_[holder] = static_cast<float>(weights[i]);
      rho += weights[i] * raw_[holder];
    }
    if (objective != nullptr) objective->data_ptr<float>()[b] = static_cast<float>(rho);
  }
  // Back through the head: layer L, then mish' and the layers below it, down to the pooled input.
  std::vector<float>* grad = &grad_raw_;
  std::vector<float>* below = &grad_head_;
  for (size_t i = head_.size(); i-- > 0;) {
    nn::ReserveFloats(*below, batch_ * head_[i].in());
    head_[i].BackwardInput(grad->data(), batch_, below->data());
    if (i > 0) nn::MishBackwardInto(head_pre_[i - 1].data(), below->data(), below->data(), batch_ * head_[i].in());
    std::swap(grad, below);
  }
  // The pooled half of the head input is the frame mean: each frame gets 1/T of its gradient.
  nn::ReserveFloats(grad_h_, rows * d);
  const float inv_frames = 1.0F / static_cast<float>(frames);
  for (int64_t b = 0; b < batch_; ++b) {
    const float* g = grad->data() + b * 2 * d;
    for (int64_t f = 0; f < frames; ++f) {
      float* row = grad_h_.data() + (b * frames + f) * d;
      for (int64_t j = 0; j < d; ++j) row[j] = g[j] * inv_frames;
    }
  }
  at::Tensor dx = torch::empty({batch_, frames, o.in_dim}, torch::kFloat32);
  trunk_.BackwardInput(tape_, batch_, grad_h_.data(), dx.data_ptr<float>());
  return dx;
}

}  // namespace rsd::critic
