// Env: the Gymnasium-style contract every benchmark environment implements (batched outside, by
// VectorEnv). An environment owns its random-number stream, reseeded by Reset(seed), so a rollout
// is a pure function of (seed, actions) and can be replayed step by step (`rsd env replay`).
//
//   std::unique_ptr<rsd::envs::Env> env = rsd::envs::MakeEnv("risky-pointmass", config);
//   std::vector<double> obs = env->Reset(7);
//   rsd::envs::StepResult r = env->Step({0.1, -0.1});   // actions are clipped to the spec's bounds
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "rsd/core/config.h"

namespace rsd::envs {

struct EnvSpec {
  std::string name;
  int obs_dim = 0;
  int act_dim = 0;
  double act_low = -1.0;
  double act_high = 1.0;
  int max_steps = 0;  // time limit: reaching it truncates (not terminates) the episode
  bool parallel_step = false;  // a step costs enough (physics) that VectorEnv spreads copies over threads
};

struct StepResult {
  std::vector<double> obs;
  double reward = 0.0;      // penalties included
  bool terminated = false;  // a true end (goal reached, fell over): no future reward
  bool reached_goal = false;  // the end was the goal (navigation); terminated without it = fell
  bool truncated = false;   // the time limit
  bool risky = false;       // the risky condition held this step (a violation)
  bool penalized = false;   // the random penalty fired this step
  // On a risky step, what the penalty adds to the reward when it fires, whether or not it fired
  // this time (0 elsewhere). Datasets store it so a critic can redraw the penalty (Bernoulli) of
  // every risky row instead of relying on the one draw the data happens to hold.
  double penalty_shift = 0.0;
  bool diverged = false;    // the simulator failed (bad qpos/qvel/qacc); the episode is truncated
};

class Env {
 public:
  virtual ~Env() = default;
  virtual const EnvSpec& spec() const = 0;
  // Starts an episode; the environment's random stream restarts from `seed`.
  virtual std::vector<double> Reset(uint64_t seed) = 0;
  virtual StepResult Step(const std::vector<double>& action) = 0;
  // Puts the environment in the state a given observation describes (for replays that start
  // mid-episode); an error naming the expected layout if that is not possible.
  virtual void SetState(const std::vector<double>& state) = 0;
  // The observation of the current state (after Reset, Step or SetState).
  virtual std::vector<double> Observation() const = 0;
  // The agent's (x, y) in the arena, for path plots; empty for environments without one.
  virtual std::vector<double> Position() const { return {}; }
  // The (x, y) a navigation task must reach; empty for tasks without a goal. The behaviour SAC's
  // progress shaping (collect.progress_shaping) needs it.
  virtual std::vector<double> Goal() const { return {}; }
};

// The checks every risky task's settings share: env.max_steps ≥ 1, env.penalty_probability in [0, 1].
void CheckEpisodeSettings(int max_steps, double penalty_probability);

// The registered environment names, e.g. {"risky-pointmass"}.
std::vector<std::string> EnvNames();

// Builds an environment by name; its settings are read from the config's [env] section (e.g.
// env.penalty, env.max_steps). An unknown name is an error listing the registered ones.
std::unique_ptr<Env> MakeEnv(std::string_view name, core::Config& config);

}  // namespace rsd::envs
