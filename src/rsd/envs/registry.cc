// The environment registry: one entry per benchmark name.
#include "rsd/core/error.h"
#include "rsd/envs/env.h"
#include "rsd/envs/mujoco/ant_obstacle.h"
#include "rsd/envs/mujoco/risky_locomotion.h"
#include "rsd/envs/point_mass.h"

namespace rsd::envs {

void CheckEpisodeSettings(int max_steps, double penalty_probability) {
  RSD_CHECK(max_steps >= 1, "env.max_steps must be at least 1, got {}", max_steps);
  RSD_CHECK(penalty_probability >= 0 && penalty_probability <= 1,
            "env.penalty_probability must lie in [0, 1], got {}", penalty_probability);
}

std::vector<std::string> EnvNames() {
  return {"risky-pointmass", "risky-ant", "risky-halfcheetah", "risky-hopper", "risky-walker2d"};
}

std::unique_ptr<Env> MakeEnv(std::string_view name, core::Config& config) {
  if (name == "risky-pointmass") return std::make_unique<RiskyPointMass>(ReadPointMassOptions(config));
  if (name == "risky-ant") return std::make_unique<RiskyAnt>(ReadAntObstacleOptions(config));
  const std::pair<std::string_view, LocomotionRobot> robots[] = {
      {"risky-halfcheetah", LocomotionRobot::kHalfCheetah},
      {"risky-hopper", LocomotionRobot::kHopper},
      {"risky-walker2d", LocomotionRobot::kWalker2d}};
  for (const auto& [robot_name, robot] : robots) {
    if (name == robot_name) return std::make_unique<RiskyLocomotion>(robot, ReadLocomotionOptions(robot, config));
  }
  RSD_FAIL("unknown environment '{}'; registered: {} (see rsd env list)", name, fmt::join(EnvNames(), ", "));
}

}  // namespace rsd::envs
