// Batched evaluation rollouts: E episodes run side by side in a VectorEnv, and the policy is asked
// for actions for every live episode in one call per step (BENCHMARKS.md's protocol: undiscounted
// returns with penalties, violations = steps in the risky condition, penalties fired, lengths).
//
//   rsd::eval::EvalRun run = rsd::eval::RunEpisodes("risky-pointmass", config, policy, 100, seed);
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rsd/agents/policy.h"
#include "rsd/core/config.h"

namespace rsd::eval {

struct EpisodeRecord {
  double episode_return = 0;
  int length = 0;
  int violations = 0;
  int penalties = 0;
  bool terminated = false;    // ended by the environment (goal or fall), not by the time limit
  bool reached_goal = false;  // terminated at the goal (navigation tasks)
  std::vector<double> path_x, path_y;  // positions visited (for arena plots); empty if none
  std::vector<double> rewards;          // per step, penalties included (returns-to-go, calibration)
};

// Where a policy was asked for a plan: the episode and the step it planned from. EvalRun keeps
// them in the order of the rows the policy saw (call by call, row by row), so per-row outputs a
// policy records (eval::PlanRecorder) can be matched to what happened afterwards.
struct DecisionPoint {
  int episode = 0;
  int step = 0;
};

struct EvalRun {
  std::vector<EpisodeRecord> episodes;
  double seconds = 0;
  int64_t policy_calls = 0;    // batched ActChunk calls
  int64_t decisions = 0;       // per-episode plans (sum of the episodes planned for over calls)
  double ms_per_decision = 0;  // wall time of Act per decision
  std::vector<DecisionPoint> decision_points;  // one per planned row, in call order
};

EvalRun RunEpisodes(const std::string& env_name, core::Config& env_config, agents::Policy& policy,
                    int episodes, uint64_t seed);

}  // namespace rsd::eval
