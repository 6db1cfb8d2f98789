// Per-dimension Gaussian normalizer for states: x̃ = (x − μ) / σ, fitted on the dataset.
//
// A dimension with (near) zero spread, such as Risky PointMass's fixed goal coordinates, gets
// σ = 1 so it maps to x − μ = 0 rather than to NaN. The normalizer is saved with every model, so a
// checkpoint evaluated on new data still uses the statistics it was trained with.
//
//   rsd::data::Normalizer n = rsd::data::Normalizer::Fit(dataset.observations, dataset.obs_dim);
//   at::Tensor z = n.Normalize(obs);      // obs [..., obs_dim] float32
#pragma once

#include <ATen/core/Tensor.h>

#include <vector>

namespace rsd::data {

class Normalizer {
 public:
  Normalizer() = default;
  Normalizer(std::vector<float> mean, std::vector<float> std);

  // Fits on a row-major [rows, dim] array.
  static Normalizer Fit(const std::vector<float>& values, int dim);

  int dim() const { return static_cast<int>(mean_.size()); }
  const std::vector<float>& mean() const { return mean_; }
  const std::vector<float>& std() const { return std_; }

  at::Tensor Normalize(const at::Tensor& x) const;     // [..., dim]
  at::Tensor Unnormalize(const at::Tensor& x) const;   // [..., dim]
  void NormalizeInPlace(std::vector<float>& values) const;  // row-major [rows, dim]

  // [2, dim] float32 tensor (row 0 mean, row 1 std) for checkpoints, and back.
  at::Tensor ToTensor() const;
  static Normalizer FromTensor(const at::Tensor& t);

 private:
  std::vector<float> mean_;
  std::vector<float> std_;
};

}  // namespace rsd::data
