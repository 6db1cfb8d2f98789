#include "rsd/diffusion/noise_schedule.h"

#include <torch/torch.h>

#include <cmath>

#include "rsd/core/error.h"

namespace rsd::diffusion {
namespace {
constexpr double kCosineOffset = 0.008;
constexpr double kCosineTimeScale = 0.985;

double CosineF(double t) {
  const double c = std::cos((kCosineTimeScale * t + kCosineOffset) / (1.0 + kCosineOffset) * M_PI / 2);
  return c * c;
}
}  // namespace

NoiseSchedule::NoiseSchedule(const ScheduleOptions& options)
    : options_(options), cosine_(options.kind == "cosine") {
  RSD_CHECK(options.kind == "linear" || options.kind == "cosine",
            "noise schedule '{}' is unknown; use linear or cosine", options.kind);
  RSD_CHECK(options.t_min > 0.0 && options.t_min < 1.0, "diffusion t_min must lie in (0, 1), got {}",
            options.t_min);
  RSD_CHECK(options.beta_min > 0.0 && options.beta_max > options.beta_min,
            "linear schedule needs 0 < beta_min < beta_max, got {} and {}", options.beta_min,
            options.beta_max);
}

double NoiseSchedule::AlphaBar(double t) const {
  if (cosine_) return CosineF(t) / CosineF(0.0);
  return std::exp(-options_.beta_min * t - 0.5 * (options_.beta_max - options_.beta_min) * t * t);
}

double NoiseSchedule::Alpha(double t) const { return std::sqrt(AlphaBar(t)); }
double NoiseSchedule::Sigma(double t) const { return std::sqrt(1.0 - AlphaBar(t)); }

at::Tensor NoiseSchedule::AlphaBar(const at::Tensor& t) const {
  const at::Tensor tf = t.to(torch::kFloat64);
  at::Tensor out;
  if (cosine_) {
    const auto f = [](const at::Tensor& x) {
      return torch::cos((kCosineTimeScale * x + kCosineOffset) / (1.0 + kCosineOffset) * M_PI / 2).pow(2);
    };
    out = f(tf) / CosineF(0.0);
  } else {
    out = torch::exp(-options_.beta_min * tf - 0.5 * (options_.beta_max - options_.beta_min) * tf * tf);
  }
  return out.to(torch::kFloat32);
}

std::vector<double> NoiseSchedule::SamplingTimes(int steps) const {
  RSD_CHECK(steps >= 1, "a sampler needs at least one step, got {}", steps);
  std::vector<double> times(steps + 1, 0.0);
  for (int i = 0; i < steps; ++i) {
    times[i] = steps == 1 ? 1.0 : 1.0 + (options_.t_min - 1.0) * static_cast<double>(i) / (steps - 1);
  }
  return times;  // times[steps] = 0: the last step lands on the clean plan (ᾱ(0) = 1)
}

}  // namespace rsd::diffusion
