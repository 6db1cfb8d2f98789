// NoiseSchedule: the variance-preserving (VP) diffusion over continuous time t ∈ [t_min, 1].
//
// x_t = α(t)·x_0 + σ(t)·ε with α = √ᾱ(t), σ = √(1 − ᾱ(t)) (paper eq. 1's corruption). Two shapes:
//   linear  β(t) = β_min + t(β_max − β_min), so ᾱ(t) = exp(−β_min·t − ½(β_max − β_min)·t²)
//           (DESIGN: β from 0.1 to 20, as CleanDiffuser's continuous VP-SDE)
//   cosine  ᾱ(t) = f(t)/f(0), f(t) = cos²(((c·t + s)/(1 + s))·π/2), s = 0.008; t is scaled by
//           c = 0.985 so that ᾱ(1) ≈ 5e-4 rather than 0, keeping x̂_0 = (x − σε)/α finite.
//
//   rsd::diffusion::NoiseSchedule schedule(rsd::diffusion::ScheduleOptions{});
//   double a = schedule.Alpha(0.5), s = schedule.Sigma(0.5);
#pragma once

#include <ATen/core/Tensor.h>

#include <string>
#include <vector>

namespace rsd::diffusion {

struct ScheduleOptions {
  std::string kind = "linear";  // linear | cosine
  double beta_min = 0.1;
  double beta_max = 20.0;
  double t_min = 1e-3;          // the smallest diffusion time used in training and sampling
};

class NoiseSchedule {
 public:
  explicit NoiseSchedule(const ScheduleOptions& options);

  double AlphaBar(double t) const;
  double Alpha(double t) const;
  double Sigma(double t) const;
  at::Tensor AlphaBar(const at::Tensor& t) const;  // elementwise, float32

  // The sampler's grid: `steps` network times evenly spaced from 1 down to t_min, then 0, where
  // the last step lands (ᾱ(0) = 1, so it returns the model's x̂_0).
  std::vector<double> SamplingTimes(int steps) const;
  const ScheduleOptions& options() const { return options_; }

 private:
  ScheduleOptions options_;
  bool cosine_;
};

}  // namespace rsd::diffusion
