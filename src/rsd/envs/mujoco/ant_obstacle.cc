#include "rsd/envs/mujoco/ant_obstacle.h"

#include <algorithm>
#include <cmath>

#include "rsd/core/error.h"
#include "rsd/envs/mujoco/mujoco_model.h"

namespace rsd::envs {
namespace {

constexpr int kNq = 15, kNv = 14, kNu = 8, kBodies = 14, kFrameSkip = 5;

std::shared_ptr<const mjModel> LoadAnt(const AntObstacleOptions& o) {
  std::shared_ptr<const mjModel> model = LoadMujocoModel("ant_obstacle.xml", o.model_xml);
  const std::string source = o.model_xml.empty() ? "ant_obstacle.xml" : o.model_xml;
  CheckJointLayout(*model, "risky-ant", kNq, kNv, kNu, source);
  RSD_CHECK(model->nbody == kBodies, "model {} has {} bodies, but risky-ant's observation needs {}",
            source, model->nbody, kBodies);
  return model;
}

EnvSpec AntSpec(const mjModel& m, const AntObstacleOptions& o) {
  EnvSpec spec;
  spec.name = "risky-ant";
  spec.obs_dim = kNq + kNv + 6 * kBodies;
  spec.act_dim = kNu;
  spec.act_low = m.actuator_ctrlrange[0];
  spec.act_high = m.actuator_ctrlrange[1];
  spec.max_steps = o.max_steps;
  spec.parallel_step = true;
  return spec;
}

}  // namespace

AntObstacleOptions ReadAntObstacleOptions(core::Config& c) {
  AntObstacleOptions o;
  o.goal_x = c.GetDouble("env.goal_x", o.goal_x);
  o.goal_y = c.GetDouble("env.goal_y", o.goal_y);
  o.disk_x = c.GetDouble("env.disk_x", o.disk_x);
  o.disk_y = c.GetDouble("env.disk_y", o.disk_y);
  o.disk_radius = c.GetDouble("env.disk_radius", o.disk_radius);
  o.penalty = c.GetDouble("env.penalty", o.penalty);
  o.penalty_probability = c.GetDouble("env.penalty_probability", o.penalty_probability);
  o.velocity_weight = c.GetDouble("env.velocity_weight", o.velocity_weight);
  o.goal_tolerance = c.GetDouble("env.goal_tolerance", o.goal_tolerance);
  o.goal_bonus = c.GetDouble("env.goal_bonus", o.goal_bonus);
  o.spawn_size = c.GetDouble("env.spawn_size", o.spawn_size);
  o.max_steps = static_cast<int>(c.GetInt("env.max_steps", o.max_steps));
  o.model_xml = c.GetString("env.model_xml", "");
  CheckEpisodeSettings(o.max_steps, o.penalty_probability);
  RSD_CHECK(o.spawn_size > 0, "env.spawn_size must be positive, got {}", o.spawn_size);
  return o;
}

RiskyAnt::RiskyAnt(const AntObstacleOptions& options)
    : MujocoEnv(LoadAnt(options), kFrameSkip, EnvSpec{}), options_(options) {
  spec_ = AntSpec(model(), options_);
}

bool RiskyAnt::InDisk(double x, double y) const {
  const double dx = x - options_.disk_x, dy = y - options_.disk_y;
  return dx * dx + dy * dy <= options_.disk_radius * options_.disk_radius;
}

std::vector<double> RiskyAnt::Observation() const {
  const mjData& d = data();
  std::vector<double> obs(d.qpos, d.qpos + kNq);
  obs.insert(obs.end(), d.qvel, d.qvel + kNv);
  for (int i = 0; i < 6 * kBodies; ++i) obs.push_back(std::clamp(d.cfrc_ext[i], -1.0, 1.0));
  return obs;
}

std::vector<double> RiskyAnt::Reset(uint64_t seed) {
  rng_ = core::Rng(seed);
  std::vector<double> qpos = InitialQpos(), qvel(kNv, 0.0);
  AddUniformNoise(qpos, 0.1, rng_);
  AddNormalNoise(qvel, 0.1, rng_);
  do {
    qpos[0] = rng_.Uniform(0, options_.spawn_size);
    qpos[1] = rng_.Uniform(0, options_.spawn_size);
  } while (InDisk(qpos[0], qpos[1]));
  SetQposQvel(qpos, qvel);
  steps_ = 0;
  return Observation();
}

StepResult RiskyAnt::Step(const std::vector<double>& action) {
  const std::vector<double> a = ClipAction(action);
  const double x0 = data().qpos[0], y0 = data().qpos[1];
  const bool ok = Simulate(a);
  ++steps_;
  if (!ok) return DivergedStep(Observation());
  StepResult r;
  r.obs = Observation();
  const double x = data().qpos[0], y = data().qpos[1];
  const double speed = std::hypot(x - x0, y - y0) / dt();
  const double distance = std::hypot(options_.goal_x - x, options_.goal_y - y);
  r.reward = -distance + options_.velocity_weight * speed;
  r.risky = InDisk(x, y);
  if (r.risky) r.penalty_shift = options_.penalty;
  if (r.risky && rng_.Bernoulli(options_.penalty_probability)) {
    r.reward += options_.penalty;
    r.penalized = true;
  }
  r.terminated = distance < options_.goal_tolerance;
  r.reached_goal = r.terminated;
  if (r.terminated) r.reward += options_.goal_bonus;
  r.truncated = !r.terminated && steps_ >= options_.max_steps;
  return r;
}

std::vector<double> RiskyAnt::Position() const { return {data().qpos[0], data().qpos[1]}; }

}  // namespace rsd::envs
