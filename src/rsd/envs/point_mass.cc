#include "rsd/envs/point_mass.h"

#include <algorithm>
#include <cmath>

#include "rsd/core/error.h"

namespace rsd::envs {

PointMassOptions ReadPointMassOptions(core::Config& c) {
  PointMassOptions o;
  o.goal_x = c.GetDouble("env.goal_x", o.goal_x);
  o.goal_y = c.GetDouble("env.goal_y", o.goal_y);
  o.disk_x = c.GetDouble("env.disk_x", o.disk_x);
  o.disk_y = c.GetDouble("env.disk_y", o.disk_y);
  o.disk_radius = c.GetDouble("env.disk_radius", o.disk_radius);
  o.penalty = c.GetDouble("env.penalty", o.penalty);
  o.penalty_probability = c.GetDouble("env.penalty_probability", o.penalty_probability);
  o.step_cost = c.GetDouble("env.step_cost", o.step_cost);
  o.max_action = c.GetDouble("env.max_action", o.max_action);
  o.goal_tolerance = c.GetDouble("env.goal_tolerance", o.goal_tolerance);
  o.max_steps = static_cast<int>(c.GetInt("env.max_steps", o.max_steps));
  CheckEpisodeSettings(o.max_steps, o.penalty_probability);
  RSD_CHECK(o.max_action > 0, "env.max_action must be positive, got {}", o.max_action);
  return o;
}

RiskyPointMass::RiskyPointMass(const PointMassOptions& options) : options_(options) {
  spec_ = EnvSpec{"risky-pointmass", 4, 2, -options.max_action, options.max_action, options.max_steps};
}

bool RiskyPointMass::InDisk(double x, double y) const {
  const double dx = x - options_.disk_x, dy = y - options_.disk_y;
  return dx * dx + dy * dy <= options_.disk_radius * options_.disk_radius;
}

std::vector<double> RiskyPointMass::Observation() const {
  return {x_, y_, options_.goal_x, options_.goal_y};
}

std::vector<double> RiskyPointMass::Reset(uint64_t seed) {
  rng_ = core::Rng(seed);
  do {
    x_ = rng_.Uniform(0.1, 0.9);
    y_ = rng_.Uniform(0.1, 0.9);
  } while (InDisk(x_, y_));
  steps_ = 0;
  return Observation();
}

StepResult RiskyPointMass::Step(const std::vector<double>& action) {
  RSD_CHECK(static_cast<int>(action.size()) == spec_.act_dim,
            "risky-pointmass takes 2 action values, got {}", action.size());
  StepResult r;
  // Reward, penalty and termination all look at the position before the move.
  const double distance = std::hypot(options_.goal_x - x_, options_.goal_y - y_);
  r.reward = -distance - options_.step_cost;
  r.risky = InDisk(x_, y_);
  if (r.risky) r.penalty_shift = options_.penalty;
  if (r.risky && rng_.Bernoulli(options_.penalty_probability)) {
    r.reward += options_.penalty;
    r.penalized = true;
  }
  r.terminated = distance < options_.goal_tolerance;
  r.reached_goal = r.terminated;
  const double ax = std::clamp(action[0], -options_.max_action, options_.max_action);
  const double ay = std::clamp(action[1], -options_.max_action, options_.max_action);
  x_ = std::clamp(x_ + ax, 0.0, 1.0);
  y_ = std::clamp(y_ + ay, 0.0, 1.0);
  ++steps_;
  r.truncated = !r.terminated && steps_ >= options_.max_steps;
  r.obs = Observation();
  return r;
}

void RiskyPointMass::SetState(const std::vector<double>& state) {
  RSD_CHECK(state.size() == 2 || state.size() == 4,
            "risky-pointmass state is 'x,y' (or the 4-D observation x,y,gx,gy), got {} values",
            state.size());
  RSD_CHECK(state[0] >= 0 && state[0] <= 1 && state[1] >= 0 && state[1] <= 1,
            "risky-pointmass position ({}, {}) lies outside the arena [0, 1]²", state[0], state[1]);
  x_ = state[0];
  y_ = state[1];
}

}  // namespace rsd::envs
