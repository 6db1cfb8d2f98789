// Risky Ant (CODAC's AntObstacle; BENCHMARKS.md "Risky Ant"): gym's ant body with ±30 motors and
// RK4 at dt = 0.1 must walk from a random start to the goal (10, 10) past a risky disk centred at
// (5, 5), radius 3.
//
//   observation (113) = qpos (15, with x, y) + qvel (14) + clip(cfrc_ext, −1, 1) (14 bodies × 6)
//   reward            = −‖goal − xy‖ + 0.1·‖v_xy‖, both after the step (v: finite difference over dt)
//   in the disk       = a violation every step; with probability 0.05 an extra −90
//   terminal          = ‖goal − xy‖ < 1, with a +1 bonus; time limit 200 steps
//
// cfrc_ext: MuJoCo ≥ 2 fills it only in mj_rnePostConstraint, which neither gym's mujoco-py envs
// nor we call, so those 84 entries are zeros — kept so the 113-D layout matches CODAC's data.
#pragma once

#include <string>

#include "rsd/core/config.h"
#include "rsd/envs/mujoco/mujoco_env.h"

namespace rsd::envs {

struct AntObstacleOptions {
  double goal_x = 10, goal_y = 10;
  double disk_x = 5, disk_y = 5, disk_radius = 3;
  double penalty = -90, penalty_probability = 0.05;
  double velocity_weight = 0.1;
  double goal_tolerance = 1, goal_bonus = 1;
  double spawn_size = 7;  // reset (x, y) uniform in [0, spawn_size]², outside the disk
  int max_steps = 200;
  std::string model_xml;
};

AntObstacleOptions ReadAntObstacleOptions(core::Config& config);

class RiskyAnt : public MujocoEnv {
 public:
  explicit RiskyAnt(const AntObstacleOptions& options = {});
  std::vector<double> Reset(uint64_t seed) override;
  StepResult Step(const std::vector<double>& action) override;
  std::vector<double> Position() const override;
  std::vector<double> Goal() const override { return {options_.goal_x, options_.goal_y}; }

  bool InDisk(double x, double y) const;
  std::vector<double> Observation() const override;
  const AntObstacleOptions& options() const { return options_; }

 private:
  AntObstacleOptions options_;
};

}  // namespace rsd::envs
