#include "rsd/data/relabel.h"

#include <fmt/format.h>

#include <cmath>

#include "rsd/core/error.h"
#include "rsd/core/rng.h"
#include "rsd/envs/mujoco/risky_locomotion.h"

namespace rsd::data {
namespace {

envs::LocomotionRobot RobotByName(const std::string& robot) {
  if (robot == "halfcheetah") return envs::LocomotionRobot::kHalfCheetah;
  if (robot == "hopper") return envs::LocomotionRobot::kHopper;
  if (robot == "walker2d") return envs::LocomotionRobot::kWalker2d;
  RSD_FAIL("--relabel takes halfcheetah, hopper or walker2d, got '{}'", robot);
}

// The observation the next state of `row` shows: next_observations if stored, else the next row
// within the same episode; none for an episode's last row without next_observations.
const float* NextObservation(const OfflineDataset& d, int64_t row) {
  if (d.has_next_observations()) return d.NextObservation(row);
  const bool episode_ends = d.terminals[row] || d.timeouts[row] || row + 1 == d.size();
  return episode_ends ? nullptr : d.Observation(row + 1);
}

}  // namespace

OfflineDataset RelabelOraac(const OfflineDataset& source, const std::string& robot, core::Config& env_config,
                            uint64_t seed) {
  const envs::LocomotionRobot kind = RobotByName(robot);
  const envs::LocomotionOptions options = envs::ReadLocomotionOptions(kind, env_config);
  envs::LocomotionOptions simulate = options;
  simulate.penalty_probability = 0;  // the re-simulation only measures; penalties are drawn here
  envs::RiskyLocomotion env(kind, simulate);
  const envs::EnvSpec spec = env.spec();
  RSD_CHECK(source.obs_dim == spec.obs_dim && source.act_dim == spec.act_dim,
            "a {} dataset has {}-D observations and {}-D actions, this one {} and {}", robot, spec.obs_dim,
            spec.act_dim, source.obs_dim, source.act_dim);
  const int nq = env.model().nq, nv = env.model().nv;

  OfflineDataset d = source;
  std::vector<float>& risky = d.infos["risky"];
  std::vector<float>& penalized = d.infos["penalized"];
  std::vector<float>& penalty_shift = d.infos["penalty_shift"];
  risky.assign(d.size(), 0.0F);
  penalized.assign(d.size(), 0.0F);
  penalty_shift.assign(d.size(), 0.0F);
  core::Rng rng(core::DeriveSeed(seed, "relabel"));
  int64_t skipped = 0;
  for (int64_t row = 0; row < d.size(); ++row) {
    bool is_risky = false;
    if (kind == envs::LocomotionRobot::kHalfCheetah) {
      const float* obs = d.Observation(row);
      std::vector<double> state(nq + nv, 0.0);  // root x = 0: nothing depends on it
      for (int i = 0; i < nq - 1; ++i) state[1 + i] = obs[i];
      for (int i = 0; i < nv; ++i) state[nq + i] = obs[nq - 1 + i];
      env.SetState(state);
      const float* a = d.Action(row);
      env.Step(std::vector<double>(a, a + d.act_dim));
      is_risky = env.FullState()[0] / env.dt() > options.risk_threshold;
    } else {
      const float* next = NextObservation(d, row);
      if (next == nullptr) {
        ++skipped;
        continue;
      }
      is_risky = std::abs(next[1]) >= options.risk_threshold;
    }
    risky[row] = is_risky ? 1.0F : 0.0F;
    if (!is_risky) continue;
    double penalized_reward = d.rewards[row] + options.penalty;
    if (kind == envs::LocomotionRobot::kHalfCheetah) {
      double ctrl = 0;
      for (int i = 0; i < d.act_dim; ++i) ctrl += 0.1 * d.Action(row)[i] * d.Action(row)[i];
      penalized_reward = options.penalty - ctrl;
    }
    // What the penalty would add here, recorded whether or not it fires (see StepResult).
    penalty_shift[row] = static_cast<float>(penalized_reward - d.rewards[row]);
    if (!rng.Bernoulli(options.penalty_probability)) continue;
    penalized[row] = 1.0F;
    d.rewards[row] = static_cast<float>(penalized_reward);
  }
  d.metadata["relabel"] = fmt::format(
      "O-RAAC penalties for {}: threshold {}, probability {}, penalty {}, seed {}{}", robot, options.risk_threshold,
      options.penalty_probability, options.penalty, seed,
      skipped > 0 ? fmt::format(" ({} episode-final rows without a next observation left unlabelled)", skipped) : "");
  d.metadata["env"] = spec.name;
  d.metadata["act_low"] = fmt::format("{}", spec.act_low);
  d.metadata["act_high"] = fmt::format("{}", spec.act_high);
  return d;
}

}  // namespace rsd::data
