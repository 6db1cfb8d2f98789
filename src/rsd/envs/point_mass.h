// Risky PointMass (CODAC; BENCHMARKS.md): a point in the unit square that must reach a goal while a
// disk in the middle randomly costs a large penalty.
//
// Observation [x, y, gx, gy]; action (dx, dy), each clipped to [−0.1, 0.1]; pos ← clip(pos + a,
// 0, 1). The reward is computed on the position *before* the move: −‖goal − pos‖ − 0.1, plus, if
// that position lies in the disk (squared distance to the centre ≤ r²), −50 with probability 0.1.
// The episode terminates when the pre-move distance to the goal is below 0.05 and is truncated
// after 100 steps. Reset draws the position uniformly in [0.1, 0.9]² until it is outside the disk.
#pragma once

#include "rsd/core/rng.h"
#include "rsd/envs/env.h"

namespace rsd::envs {

struct PointMassOptions {
  double goal_x = 0.1, goal_y = 0.1;
  double disk_x = 0.5, disk_y = 0.5, disk_radius = 0.3;
  double penalty = -50.0;
  double penalty_probability = 0.1;
  double step_cost = 0.1;
  double max_action = 0.1;
  double goal_tolerance = 0.05;
  int max_steps = 100;
};

PointMassOptions ReadPointMassOptions(core::Config& config);

class RiskyPointMass : public Env {
 public:
  explicit RiskyPointMass(const PointMassOptions& options = {});
  const EnvSpec& spec() const override { return spec_; }
  std::vector<double> Reset(uint64_t seed) override;
  StepResult Step(const std::vector<double>& action) override;
  void SetState(const std::vector<double>& state) override;
  std::vector<double> Position() const override { return {x_, y_}; }
  std::vector<double> Goal() const override { return {options_.goal_x, options_.goal_y}; }
  std::vector<double> Observation() const override;

  bool InDisk(double x, double y) const;
  const PointMassOptions& options() const { return options_; }

 private:
  PointMassOptions options_;
  EnvSpec spec_;
  core::Rng rng_{0};
  double x_ = 0.5, y_ = 0.5;
  int steps_ = 0;
};

}  // namespace rsd::envs
