#include "rsd/distributed/gradient_averager.h"

#include <torch/torch.h>

#include <algorithm>

#include "rsd/core/error.h"

namespace rsd::distributed {

GradientAverager::GradientAverager(ProcessGroup& group, double bucket_mb)
    : group_(group), bucket_elements_(std::max<int64_t>(1, static_cast<int64_t>(bucket_mb * 1024 * 1024 / 4))) {
  RSD_CHECK(bucket_mb > 0, "the all-reduce bucket size must be positive (MiB), got {}", bucket_mb);
}

int GradientAverager::AddGroup(std::vector<at::Tensor> parameters, bool same_graph) {
  for (const at::Tensor& p : parameters) elements_ += p.numel();
  groups_.push_back(std::move(parameters));
  same_graph_.push_back(same_graph);
  return static_cast<int>(groups_.size()) - 1;
}

std::vector<double> GradientAverager::Average(const std::vector<double>& weights,
                                              const std::vector<double>& scalars) {
  RSD_CHECK(weights.size() == groups_.size(), "GradientAverager: {} weights for {} parameter groups", weights.size(),
            groups_.size());
  const auto n_groups = static_cast<int64_t>(groups_.size());
  const auto n_scalars = static_cast<int64_t>(scalars.size());
  // Layout: [w_r · grad of every parameter, group by group | w_r per group | scalars], float32.
  const int64_t total = elements_ + n_groups + n_scalars;
  if (!flat_.defined() || flat_.numel() != total) flat_ = torch::empty({total}, torch::kFloat32);
  at::Tensor& flat = flat_;
  float* out = flat.data_ptr<float>();
  int64_t offset = 0;
  for (int64_t g = 0; g < n_groups; ++g) {
    const auto w = static_cast<float>(weights[g]);
    for (const at::Tensor& p : groups_[g]) {
      at::Tensor view = flat.narrow(0, offset, p.numel());
      const at::Tensor& grad = p.grad();
      if (grad.defined()) {
        view.copy_(grad.reshape({-1}));
        if (w != 1.0F) view.mul_(w);
      } else {
        view.zero_();
      }
      offset += p.numel();
    }
  }
  for (int64_t g = 0; g < n_groups; ++g) out[offset + g] = static_cast<float>(weights[g]);
  for (int64_t i = 0; i < n_scalars; ++i) out[offset + n_groups + i] = static_cast<float>(scalars[i]);

  std::vector<at::Tensor> buckets;
  for (int64_t start = 0; start < total; start += bucket_elements_) {
    buckets.push_back(flat.narrow(0, start, std::min(bucket_elements_, total - start)));
  }
  group_.SumInPlace(buckets);

  offset = 0;
  for (int64_t g = 0; g < n_groups; ++g) {
    const float weight_sum = out[elements_ + g];
    const float scale = weight_sum > 0.0F ? 1.0F / weight_sum : 0.0F;
    for (at::Tensor& p : groups_[g]) {
      const at::Tensor summed = flat.narrow(0, offset, p.numel()).view(p.sizes());
      offset += p.numel();
      if (!p.grad().defined()) {
        if (same_graph_[g]) continue;  // no rank has one (AddGroup)
        p.mutable_grad() = torch::zeros_like(p);
      }
      p.mutable_grad().copy_(summed).mul_(scale);
    }
  }
  std::vector<double> sums(scalars.size());
  for (int64_t i = 0; i < n_scalars; ++i) sums[i] = out[elements_ + n_groups + i];
  return sums;
}

}  // namespace rsd::distributed
