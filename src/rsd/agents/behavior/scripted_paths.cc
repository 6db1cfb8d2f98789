#include "rsd/agents/behavior/scripted_paths.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "rsd/agents/behavior/collector.h"
#include "rsd/core/error.h"
#include "rsd/core/rng.h"

namespace rsd::agents {

ScriptedPathOptions ReadScriptedPathOptions(core::Config& c) {
  ScriptedPathOptions o;
  if (!c.Has("scripted.episodes")) return o;
  o.episodes = c.GetInt("scripted.episodes", o.episodes);
  o.straight_share = c.GetDouble("scripted.straight_share", o.straight_share);
  o.margin = c.GetDouble("scripted.margin", o.margin);
  o.action_noise = c.GetDouble("scripted.action_noise", o.action_noise);
  RSD_CHECK(o.episodes >= 0, "scripted.episodes must be ≥ 0 (0: no scripted episodes), got {}", o.episodes);
  RSD_CHECK(o.straight_share >= 0 && o.straight_share <= 1,
            "scripted.straight_share is a probability: it must lie in [0, 1], got {}", o.straight_share);
  RSD_CHECK(o.margin >= 0, "scripted.margin must be ≥ 0 (distance outside the disk's edge), got {}", o.margin);
  RSD_CHECK(o.action_noise >= 0, "scripted.action_noise must be ≥ 0 (a standard deviation), got {}",
            o.action_noise);
  return o;
}

void CheckScriptedPathsTask(const std::string& env_name, const ScriptedPathOptions& options) {
  RSD_CHECK(options.episodes == 0 || env_name == "risky-pointmass",
            "scripted.episodes = {}: scripted paths drive round Risky PointMass's disk; {} has none. "
            "Leave [scripted] out for this task",
            options.episodes, env_name);
}

std::string ScriptedPathName(ScriptedPath path) {
  switch (path) {
    case ScriptedPath::kStraight: return "straight";
    case ScriptedPath::kClockwise: return "clockwise";
    case ScriptedPath::kCounterClockwise: return "counter-clockwise";
  }
  return "?";
}

bool SegmentMeetsDisk(double x0, double y0, double x1, double y1, double cx, double cy, double radius) {
  const double dx = x1 - x0, dy = y1 - y0, length2 = dx * dx + dy * dy;
  const double t = length2 > 0 ? std::clamp(((cx - x0) * dx + (cy - y0) * dy) / length2, 0.0, 1.0) : 0.0;
  return std::hypot(x0 + t * dx - cx, y0 + t * dy - cy) < radius;
}

std::array<double, 2> ScriptedAction(const envs::PointMassOptions& task, ScriptedPath path, double margin, double x,
                                     double y) {
  double target_x = task.goal_x, target_y = task.goal_y;
  const double radius = task.disk_radius + margin;
  if (path != ScriptedPath::kStraight &&
      SegmentMeetsDisk(x, y, task.goal_x, task.goal_y, task.disk_x, task.disk_y, radius)) {
    // Polar angle of the position seen from the disk's centre. The tangent points of the grown
    // disk lie acos(R / d) either side of it; on (or inside) the edge, where that angle is 0, the
    // target is one step's arc further along, so the controller follows the edge.
    const double rx = x - task.disk_x, ry = y - task.disk_y, distance = std::hypot(rx, ry);
    const double sweep = std::max(std::acos(std::min(1.0, radius / std::max(distance, 1e-12))),
                                  task.max_action / radius);
    const double angle = std::atan2(ry, rx) + (path == ScriptedPath::kCounterClockwise ? sweep : -sweep);
    target_x = task.disk_x + radius * std::cos(angle);
    target_y = task.disk_y + radius * std::sin(angle);
  }
  const double dx = target_x - x, dy = target_y - y;
  const double largest = std::max(std::abs(dx), std::abs(dy));
  const double scale = largest > task.max_action ? task.max_action / largest : 1.0;
  return {dx * scale, dy * scale};
}

ScriptedPathCounts AppendScriptedPaths(data::OfflineDataset& d, const std::string& env_name, core::Config& env_config,
                                       const ScriptedPathOptions& options, uint64_t seed) {
  CheckScriptedPathsTask(env_name, options);
  const envs::PointMassOptions task = envs::ReadPointMassOptions(env_config);
  envs::RiskyPointMass env(task);
  RSD_CHECK(d.obs_dim == env.spec().obs_dim && d.act_dim == env.spec().act_dim,
            "scripted paths append {}-D observations and {}-D actions to a dataset of {} and {}",
            env.spec().obs_dim, env.spec().act_dim, d.obs_dim, d.act_dim);
  RSD_CHECK(d.size() == 0 || d.terminals.back() == 1 || d.timeouts.back() == 1,
            "scripted episodes must start after a finished episode, but the dataset's last row ends none");
  core::Rng choice_rng(core::DeriveSeed(seed, "scripted-path"));
  core::Rng noise_rng(core::DeriveSeed(seed, "scripted-noise"));
  ScriptedPathCounts counts;
  const int64_t first_row = d.size();
  for (int64_t e = 0; e < options.episodes; ++e) {
    ScriptedPath path = ScriptedPath::kStraight;
    if (!choice_rng.Bernoulli(options.straight_share)) {
      path = choice_rng.Bernoulli(0.5) ? ScriptedPath::kClockwise : ScriptedPath::kCounterClockwise;
    }
    const int kind = static_cast<int>(path);
    ++counts.episodes[kind];
    std::vector<double> obs = env.Reset(core::DeriveSeed(seed, "scripted-episode", static_cast<uint64_t>(e)));
    while (true) {
      const std::vector<double> xy = env.Position();
      const std::array<double, 2> planned = ScriptedAction(task, path, options.margin, xy[0], xy[1]);
      std::vector<double> action(2);
      for (int k = 0; k < 2; ++k) {
        action[k] = std::clamp(planned[k] + options.action_noise * noise_rng.Normal(), -task.max_action,
                               task.max_action);
      }
      const envs::StepResult r = env.Step(action);
      AppendTransition(d, obs, action, r, false);
      counts.risky_steps[kind] += r.risky ? 1 : 0;
      counts.penalties[kind] += r.penalized ? 1 : 0;
      if (r.terminated || r.truncated) break;
      obs = r.obs;
    }
  }
  counts.rows = d.size() - first_row;
  d.metadata["scripted_episodes"] = std::to_string(options.episodes);
  d.metadata["scripted_first_row"] = std::to_string(first_row);
  d.metadata["scripted_recipe"] = fmt::format(
      "risky-pointmass controller at the action limit: straight to the goal (share {}), else clockwise or "
      "counter-clockwise round the disk grown by {} (half each), N(0, {}²) action noise; {} / {} / {} episodes, "
      "risky steps {} / {} / {}, penalties {} / {} / {} (straight / clockwise / counter-clockwise)",
      options.straight_share, options.margin, options.action_noise, counts.episodes[0], counts.episodes[1],
      counts.episodes[2], counts.risky_steps[0], counts.risky_steps[1], counts.risky_steps[2], counts.penalties[0],
      counts.penalties[1], counts.penalties[2]);
  return counts;
}

}  // namespace rsd::agents
