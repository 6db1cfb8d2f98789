// O-RAAC's relabelling: applies the stochastic penalties of the risk-sensitive locomotion tasks
// (BENCHMARKS.md) to a D4RL dataset a user already has, so published data can be used with rsd.
//
//   hopper / walker2d: risky when the stored pitch after the step (next observation[1] = qpos[2])
//                      lies outside (−bound, bound); penalized with the env's probability: +penalty.
//   halfcheetah:       the observation lacks the root x, so each transition is re-simulated from
//                      its stored state (x = 0, qpos[1:] and qvel from the observation) with its
//                      action on rsd's cheetah model; risky when that forward velocity exceeds the
//                      threshold; a penalized step's reward becomes penalty − 0.1‖a‖² (the penalty
//                      replaces the forward term, the control cost is recomputed from the action).
// Thresholds, probabilities and sizes come from the env.* settings, as for the live environments.
//
//   rsd::data::OfflineDataset d = rsd::data::RelabelOraac(LoadD4rl("hopper-medium-v2.hdf5"), "hopper", config, 0);
#pragma once

#include <string>

#include "rsd/core/config.h"
#include "rsd/data/offline_dataset.h"

namespace rsd::data {

OfflineDataset RelabelOraac(const OfflineDataset& source, const std::string& robot, core::Config& env_config,
                            uint64_t seed);

}  // namespace rsd::data
