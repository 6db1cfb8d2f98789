// Risk-sensitive locomotion (O-RAAC; BENCHMARKS.md "Risk-sensitive locomotion"): gym v3's
// HalfCheetah, Hopper and Walker2d on rsd's own MJCF models, with O-RAAC's stochastic penalties.
//
// The three robots differ only in facts — model, frame skip, observation clipping, reward weights,
// reset noise, the healthy rule and the risky rule — so they are one class driven by a table
// (LocomotionRobot) rather than three near-copies.
//
//   reward   = Δx/dt + healthy_reward − ctrl_cost_weight·‖a‖²   (Δx: root x over the frame-skipped step)
//   risky    = cheetah: Δx/dt > env.risk_threshold;  hopper/walker: |pitch after the step| ≥ threshold
//   penalty  = with env.penalty_probability: cheetah replaces the forward term by env.penalty;
//              hopper/walker add env.penalty
//   terminal = hopper/walker leave their healthy range; time limit env.max_steps (paper: 500)
#pragma once

#include <string>

#include "rsd/core/config.h"
#include "rsd/envs/mujoco/mujoco_env.h"

namespace rsd::envs {

enum class LocomotionRobot { kHalfCheetah, kHopper, kWalker2d };

struct LocomotionOptions {
  int max_steps = 500;
  double risk_threshold = 0;       // cheetah: forward-velocity threshold; hopper/walker: pitch bound
  double penalty = 0;              // the penalty's size (negative)
  double penalty_probability = 0;  // chance a risky step is penalized
  std::string model_xml;           // a user's MJCF with the same joints; empty: rsd's own model
};

// The robot's O-RAAC defaults (cheetah: threshold 4 (medium/mixed data; 10 for expert), p 0.05,
// −70; hopper: 0.1, p 0.1, −50; walker: 0.5, p 0.1, −30), overridden by env.* keys.
LocomotionOptions ReadLocomotionOptions(LocomotionRobot robot, core::Config& config);

class RiskyLocomotion : public MujocoEnv {
 public:
  RiskyLocomotion(LocomotionRobot robot, const LocomotionOptions& options);
  std::vector<double> Reset(uint64_t seed) override;
  StepResult Step(const std::vector<double>& action) override;
  // (x, z) of the root: the planar robots' position for path plots.
  std::vector<double> Position() const override;

  // gym v3's health rule on the current state (always true for the cheetah).
  bool IsHealthy() const;
  std::vector<double> Observation() const override;
  const LocomotionOptions& options() const { return options_; }

 private:
  LocomotionRobot robot_;
  LocomotionOptions options_;
};

}  // namespace rsd::envs
