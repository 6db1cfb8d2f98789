// Ema: exponential moving average of a module's parameters, used for sampling (DESIGN: 0.9999).
//
// The average lives in a second module of the same architecture, so it can be evaluated, saved
// and loaded like any model. Early in training the decay ramps up as min(decay, (1+n)/(10+n)) so
// the average is not dominated by the random initialisation.
//
//   rsd::nn::UpdateEma(*ema_model, *model, 0.9999, step);
#pragma once

#include <torch/nn/module.h>

#include <cstdint>

namespace rsd::nn {

// shadow ← d·shadow + (1−d)·live for every parameter (buffers are copied), d = ramped decay.
void UpdateEma(torch::nn::Module& shadow, const torch::nn::Module& live, double decay, int64_t step);

// Copies every parameter and buffer of `source` into `target` (same architecture).
void CopyWeights(torch::nn::Module& target, const torch::nn::Module& source);

}  // namespace rsd::nn
