#include "rsd/eval/rollout.h"

#include <torch/torch.h>

#include <chrono>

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
  for (int t = 0; t < spec.max_steps && !envs.all_done(); ++t) {
    // Gather the live episodes into one batch.
    std::vector<int> live;
    for (int i = 0; i < episodes; ++i) {
      if (!envs.done(i)) live.push_back(i);
    }
    at::Tensor batch = torch::empty({static_cast<int64_t>(live.size()), spec.obs_dim}, torch::kFloat32);
    for (size_t k = 0; k < live.size(); ++k) {
      for (int d = 0; d < spec.obs_dim; ++d) batch[k][d] = static_cast<float>(obs[live[k]][d]);
    }
    const auto act_start = std::chrono::steady_clock::now();
    const at::Tensor actions = policy.Act(batch).to(torch::kFloat64).contiguous();
    act_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - act_start).count();
    RSD_CHECK(actions.dim() == 2 && actions.size(0) == static_cast<int64_t>(live.size()) &&
                  actions.size(1) == spec.act_dim,
              "policy returned actions [{}], expected [{}, {}]", fmt::join(actions.sizes(), ", "),
              live.size(), spec.act_dim);
    ++run.policy_calls;
    run.decisions += static_cast<int64_t>(live.size());

    std::vector<std::vector<double>> all_actions(episodes, std::vector<double>(spec.act_dim, 0.0));
    const double* a = actions.data_ptr<double>();
    for (size_t k = 0; k < live.size(); ++k) {
      all_actions[live[k]].assign(a + k * spec.act_dim, a + (k + 1) * spec.act_dim);
    }
    const std::vector<envs::StepResult> results = envs.Step(all_actions);
    for (int i : live) {
      const envs::StepResult& r = results[i];
      EpisodeRecord& e = run.episodes[i];
      e.episode_return += r.reward;
      e.length += 1;
      e.violations += r.risky ? 1 : 0;
      e.penalties += r.penalized ? 1 : 0;
      e.terminated = r.terminated;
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
