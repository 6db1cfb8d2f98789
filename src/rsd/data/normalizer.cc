#include "rsd/data/normalizer.h"

#include <torch/torch.h>

#include <cmath>

#include "rsd/core/error.h"

namespace rsd::data {
namespace {
// Below this spread a dimension is treated as constant.
constexpr double kMinStd = 1e-6;
}  // namespace

Normalizer::Normalizer(std::vector<float> mean, std::vector<float> std)
    : mean_(std::move(mean)), std_(std::move(std)) {
  RSD_CHECK(mean_.size() == std_.size(), "normalizer mean has {} entries, std {}", mean_.size(),
            std_.size());
}

Normalizer Normalizer::Fit(const std::vector<float>& values, int dim) {
  RSD_CHECK(dim > 0 && !values.empty() && values.size() % dim == 0,
            "cannot fit a normalizer: {} values do not form rows of width {}", values.size(), dim);
  const size_t rows = values.size() / dim;
  std::vector<double> sum(dim, 0.0), sq(dim, 0.0);
  for (size_t r = 0; r < rows; ++r) {
    for (int d = 0; d < dim; ++d) sum[d] += values[r * dim + d];
  }
  std::vector<float> mean(dim), std(dim);
  for (int d = 0; d < dim; ++d) mean[d] = static_cast<float>(sum[d] / rows);
  // Two passes for the variance: numerically safer than E[x²] − E[x]².
  for (size_t r = 0; r < rows; ++r) {
    for (int d = 0; d < dim; ++d) {
      const double c = values[r * dim + d] - mean[d];
      sq[d] += c * c;
    }
  }
  for (int d = 0; d < dim; ++d) {
    const double s = std::sqrt(sq[d] / rows);
    std[d] = s < kMinStd ? 1.0F : static_cast<float>(s);
  }
  return Normalizer(std::move(mean), std::move(std));
}

at::Tensor Normalizer::Normalize(const at::Tensor& x) const {
  RSD_CHECK(x.size(-1) == dim(), "normalizer expects width {}, got a tensor of shape {}", dim(),
            fmt::format("[{}]", fmt::join(x.sizes(), ", ")));
  const at::Tensor t = ToTensor().to(x.options());
  return (x - t[0]) / t[1];
}

at::Tensor Normalizer::Unnormalize(const at::Tensor& x) const {
  RSD_CHECK(x.size(-1) == dim(), "normalizer expects width {}, got a tensor of shape {}", dim(),
            fmt::format("[{}]", fmt::join(x.sizes(), ", ")));
  const at::Tensor t = ToTensor().to(x.options());
  return x * t[1] + t[0];
}

void Normalizer::NormalizeInPlace(std::vector<float>& values) const {
  const int n = dim();
  for (size_t i = 0; i < values.size(); ++i) values[i] = (values[i] - mean_[i % n]) / std_[i % n];
}

at::Tensor Normalizer::ToTensor() const {
  return torch::stack({torch::tensor(mean_, torch::kFloat32), torch::tensor(std_, torch::kFloat32)});
}

Normalizer Normalizer::FromTensor(const at::Tensor& t) {
  RSD_CHECK(t.dim() == 2 && t.size(0) == 2, "normalizer tensor must be [2, dim], got {}",
            fmt::format("[{}]", fmt::join(t.sizes(), ", ")));
  const at::Tensor c = t.to(torch::kFloat32).contiguous();
  const float* p = c.data_ptr<float>();
  const int64_t n = c.size(1);
  return Normalizer(std::vector<float>(p, p + n), std::vector<float>(p + n, p + 2 * n));
}

}  // namespace rsd::data
