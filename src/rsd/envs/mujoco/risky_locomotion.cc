#include "rsd/envs/mujoco/risky_locomotion.h"

#include <algorithm>
#include <cmath>

#include "rsd/core/error.h"
#include "rsd/envs/mujoco/mujoco_model.h"

namespace rsd::envs {
namespace {

// Facts per robot (BENCHMARKS.md's table and gym v3's definitions).
struct RobotFacts {
  const char* name;
  const char* model_file;
  int nq, nv, nu;
  int frame_skip;
  double qvel_clip;         // observation clips qvel to ±this (0: no clipping)
  double healthy_reward;    // paid every step (gym v3 pays it whenever it terminates on unhealth)
  double ctrl_cost_weight;  // times ‖a‖²
  double qpos_noise;        // reset: qpos0 + U(±qpos_noise)
  double qvel_noise;        // reset: qvel + U(±qvel_noise), or qvel_noise·N(0,1) if gaussian_qvel
  bool gaussian_qvel;
  bool can_fall;            // healthy rule applies
  double z_low, z_high;     // healthy torso height (qpos[1]) range, open interval
  double pitch_bound;       // healthy |qpos[2]| < pitch_bound
  double state_bound;       // healthy |qpos[2:], qvel| < state_bound (hopper only; 0: unused)
  bool velocity_risk;       // risky rule: forward velocity (cheetah) or pitch (hopper, walker)
  double risk_threshold, penalty_probability, penalty;
};

constexpr double kInf = HUGE_VAL;

const RobotFacts& Facts(LocomotionRobot robot) {
  static const RobotFacts cheetah{"risky-halfcheetah", "half_cheetah.xml", 9, 9, 6, 5, 0, 0, 0.1, 0.1,
                                  0.1, true, false, -kInf, kInf, kInf, 0, true, 4.0, 0.05, -70.0};
  static const RobotFacts hopper{"risky-hopper", "hopper.xml", 6, 6, 3, 4, 10, 1, 1e-3, 5e-3,
                                 5e-3, false, true, 0.7, kInf, 0.2, 100, false, 0.1, 0.1, -50.0};
  static const RobotFacts walker{"risky-walker2d", "walker2d.xml", 9, 9, 6, 4, 10, 1, 1e-3, 5e-3,
                                 5e-3, false, true, 0.8, 2.0, 1.0, 0, false, 0.5, 0.1, -30.0};
  switch (robot) {
    case LocomotionRobot::kHalfCheetah: return cheetah;
    case LocomotionRobot::kHopper: return hopper;
    case LocomotionRobot::kWalker2d: return walker;
  }
  RSD_FAIL("unknown locomotion robot");
}

EnvSpec MakeSpec(const RobotFacts& f, const LocomotionOptions& o) {
  EnvSpec spec;
  spec.name = f.name;
  spec.obs_dim = (f.nq - 1) + f.nv;  // qpos without the root x, then qvel
  spec.act_dim = f.nu;
  spec.act_low = -1.0;
  spec.act_high = 1.0;
  spec.max_steps = o.max_steps;
  spec.parallel_step = true;
  return spec;
}

std::shared_ptr<const mjModel> LoadChecked(const RobotFacts& f, const LocomotionOptions& o) {
  std::shared_ptr<const mjModel> model = LoadMujocoModel(f.model_file, o.model_xml);
  CheckJointLayout(*model, f.name, f.nq, f.nv, f.nu, o.model_xml.empty() ? f.model_file : o.model_xml);
  return model;
}

}  // namespace

LocomotionOptions ReadLocomotionOptions(LocomotionRobot robot, core::Config& c) {
  const RobotFacts& f = Facts(robot);
  LocomotionOptions o;
  o.max_steps = static_cast<int>(c.GetInt("env.max_steps", o.max_steps));
  o.risk_threshold = c.GetDouble("env.risk_threshold", f.risk_threshold);
  o.penalty = c.GetDouble("env.penalty", f.penalty);
  o.penalty_probability = c.GetDouble("env.penalty_probability", f.penalty_probability);
  o.model_xml = c.GetString("env.model_xml", "");
  CheckEpisodeSettings(o.max_steps, o.penalty_probability);
  RSD_CHECK(o.risk_threshold > 0, "env.risk_threshold must be positive, got {}", o.risk_threshold);
  return o;
}

RiskyLocomotion::RiskyLocomotion(LocomotionRobot robot, const LocomotionOptions& options)
    : MujocoEnv(LoadChecked(Facts(robot), options), Facts(robot).frame_skip, MakeSpec(Facts(robot), options)),
      robot_(robot),
      options_(options) {}

std::vector<double> RiskyLocomotion::Observation() const {
  const RobotFacts& f = Facts(robot_);
  const mjData& d = data();
  std::vector<double> obs(d.qpos + 1, d.qpos + f.nq);
  for (int i = 0; i < f.nv; ++i) {
    obs.push_back(f.qvel_clip > 0 ? std::clamp(d.qvel[i], -f.qvel_clip, f.qvel_clip) : d.qvel[i]);
  }
  return obs;
}

bool RiskyLocomotion::IsHealthy() const {
  const RobotFacts& f = Facts(robot_);
  if (!f.can_fall) return true;
  const mjData& d = data();
  const double z = d.qpos[1], pitch = d.qpos[2];
  if (!(z > f.z_low && z < f.z_high && std::abs(pitch) < f.pitch_bound)) return false;
  if (f.state_bound > 0) {
    for (int i = 2; i < f.nq; ++i) {
      if (!(std::abs(d.qpos[i]) < f.state_bound)) return false;
    }
    for (int i = 0; i < f.nv; ++i) {
      if (!(std::abs(d.qvel[i]) < f.state_bound)) return false;
    }
  }
  return true;
}

std::vector<double> RiskyLocomotion::Reset(uint64_t seed) {
  const RobotFacts& f = Facts(robot_);
  rng_ = core::Rng(seed);
  std::vector<double> qpos = InitialQpos(), qvel(f.nv, 0.0);
  AddUniformNoise(qpos, f.qpos_noise, rng_);
  if (f.gaussian_qvel) {
    AddNormalNoise(qvel, f.qvel_noise, rng_);
  } else {
    AddUniformNoise(qvel, f.qvel_noise, rng_);
  }
  SetQposQvel(qpos, qvel);
  steps_ = 0;
  return Observation();
}

StepResult RiskyLocomotion::Step(const std::vector<double>& action) {
  const RobotFacts& f = Facts(robot_);
  const std::vector<double> a = ClipAction(action);
  const double x_before = data().qpos[0];
  const bool ok = Simulate(a);
  ++steps_;
  if (!ok) return DivergedStep(Observation());
  StepResult r;
  r.obs = Observation();
  const double forward_velocity = (data().qpos[0] - x_before) / dt();
  double ctrl_cost = 0;
  for (double v : a) ctrl_cost += f.ctrl_cost_weight * v * v;
  double forward_term = forward_velocity;
  double extra = 0;
  if (f.velocity_risk) {
    r.risky = forward_velocity > options_.risk_threshold;
  } else {
    r.risky = std::abs(data().qpos[2]) >= options_.risk_threshold;  // outside the open interval
  }
  if (r.risky) {
    // O-RAAC's cheetah: the penalty replaces the forward reward; elsewhere it is added.
    r.penalty_shift = f.velocity_risk ? options_.penalty - forward_velocity : options_.penalty;
  }
  if (r.risky && rng_.Bernoulli(options_.penalty_probability)) {
    r.penalized = true;
    if (f.velocity_risk) {
      forward_term = options_.penalty;  // O-RAAC's cheetah: the penalty replaces the forward reward
    } else {
      extra = options_.penalty;
    }
  }
  r.reward = forward_term + f.healthy_reward - ctrl_cost + extra;
  r.terminated = !IsHealthy();
  r.truncated = !r.terminated && steps_ >= options_.max_steps;
  return r;
}

std::vector<double> RiskyLocomotion::Position() const { return {data().qpos[0], data().qpos[1]}; }

}  // namespace rsd::envs
