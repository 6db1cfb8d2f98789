#include "rsd/eval/rollout.h"

#include <torch/torch.h>

#include <chrono>
#include <deque>

#include "rsd/core/error.h"
#include "rsd/core/log.h"
#include "rsd/envs/vector_env.h"

namespace rsd::eval {

EvalRun RunEpisodes(const std::string& env_name, core::Config& env_config, agents::Policy& policy,
                    int episodes, uint64_t seed) {
  RSD_CHECK(episodes >= 1, "evaluation needs at least one episode, got {}", episodes);
  const auto start = std::chrono::steady_clock::now();
  envs::VectorEnv envs(env_name, env_config, episodes);
  const envs::EnvSpec spec = envs.spec();
  std::vector<std::vector<double>> obs = envs.Reset(seed);
  EvalRun run;
  run.episodes.resize(episodes);
  for (int i = 0; i < episodes; ++i) {
    const std::vector<double> p = envs.at(i).Position();
    if (!p.empty()) {
      run.episodes[i].path_x.push_back(p[0]);
      run.episodes[i].path_y.push_back(p[1]);
    }
  }
  double act_seconds = 0;
  core::ProgressLine progress("eval", spec.max_steps);
  // Actions still to run per episode (a policy may hand out K at a time, ActChunk); an episode
  // asks for new ones when its queue is empty, and all such episodes are planned in one batch.
  std::vector<std::deque<std::vector<double>>> pending(episodes);
  for (int t = 0; t < spec.max_steps && !envs.all_done(); ++t) {
    std::vector<int> live, replan;
    for (int i = 0; i < episodes; ++i) {
      if (envs.done(i)) continue;
      live.push_back(i);
      if (pending[i].empty()) replan.push_back(i);
    }
    if (!replan.empty()) {
      at::Tensor batch = torch::empty({static_cast<int64_t>(replan.size()), spec.obs_dim}, torch::kFloat32);
      float* b = batch.data_ptr<float>();
      for (size_t k = 0; k < replan.size(); ++k) {
        for (int d = 0; d < spec.obs_dim; ++d) b[k * spec.obs_dim + d] = static_cast<float>(obs[replan[k]][d]);
      }
      const auto act_start = std::chrono::steady_clock::now();
      const at::Tensor chunk = policy.ActChunk(batch).to(torch::kFloat64).contiguous();
      act_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - act_start).count();
      RSD_CHECK(chunk.dim() == 3 && chunk.size(0) == static_cast<int64_t>(replan.size()) && chunk.size(1) >= 1 &&
                    chunk.size(2) == spec.act_dim,
                "policy returned actions [{}], expected [{}, K, {}]", fmt::join(chunk.sizes(), ", "), replan.size(),
                spec.act_dim);
      ++run.policy_calls;
      run.decisions += static_cast<int64_t>(replan.size());
      for (int i : replan) run.decision_points.push_back({i, t});
      const int64_t steps = chunk.size(1);
      const double* a = chunk.data_ptr<double>();
      for (size_t k = 0; k < replan.size(); ++k) {
        for (int64_t j = 0; j < steps; ++j) {
          const double* row = a + (k * steps + j) * spec.act_dim;
          pending[replan[k]].emplace_back(row, row + spec.act_dim);
        }
      }
    }
    std::vector<std::vector<double>> all_actions(episodes, std::vector<double>(spec.act_dim, 0.0));
    for (int i : live) {
      all_actions[i] = std::move(pending[i].front());
      pending[i].pop_front();
    }
    const std::vector<envs::StepResult> results = envs.Step(all_actions);
    for (int i : live) {
      const envs::StepResult& r = results[i];
      EpisodeRecord& e = run.episodes[i];
      e.episode_return += r.reward;
      e.rewards.push_back(r.reward);
      e.length += 1;
      e.violations += r.risky ? 1 : 0;
      e.penalties += r.penalized ? 1 : 0;
      e.terminated = r.terminated;
      e.reached_goal = r.reached_goal;
      obs[i] = r.obs;
      const std::vector<double> p = envs.at(i).Position();
      if (!p.empty()) {
        e.path_x.push_back(p[0]);
        e.path_y.push_back(p[1]);
      }
    }
    progress.Update(t + 1, fmt::format("{} live", live.size()));
  }
  progress.Finish();
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.ms_per_decision = run.decisions > 0 ? 1000.0 * act_seconds / static_cast<double>(run.decisions) : 0;
  return run;
}

}  // namespace rsd::eval
