// Scripted episodes for Risky PointMass: a controller that drives straight at the goal or round the
// risky disk, one way or the other, appended to the behaviour SAC's replay buffer.
//
// Why: on the replay buffer alone (CODAC's recipe) every trained critic rates a fast straight path
// across the disk above both detours round it — the buffer holds 308 risky steps, 35 rows near the
// disk's centre and no fast path through it or round it (docs/results/baselines_cpu.md, session
// 31). These episodes show the three paths whose returns a risk-sensitive critic must tell apart:
// crossings, where each risky step draws the task's penalty, and detours that never pay one.
// Every method of a suite trains on the same file; `rsd collect` records the recipe in its
// metadata, and the whole file is reproducible from collect.seed.
//
//   [scripted]
//   episodes = 400          # appended after the replay buffer's 11,000 rows
//
//   rsd::agents::AppendScriptedPaths(dataset, "risky-pointmass", config, options, seed);
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "rsd/core/config.h"
#include "rsd/data/offline_dataset.h"
#include "rsd/envs/point_mass.h"

namespace rsd::agents {

struct ScriptedPathOptions {
  int64_t episodes = 0;             // 0: none (CODAC's recipe)
  double straight_share = 1.0 / 3;  // the rest is split evenly between the two ways round
  double margin = 0.05;             // how far outside the disk's edge a detour keeps
  double action_noise = 0.02;       // N(0, σ²) added to each action coordinate before the clip
};

// Reads [scripted] only when scripted.episodes is given, so a recipe without it resolves to the
// same collect_config (and writes the same file) as before the option existed.
ScriptedPathOptions ReadScriptedPathOptions(core::Config& config);

// An error unless `env_name` is risky-pointmass or no scripted episode is asked for; `rsd collect`
// calls it before any training, AppendScriptedPaths again.
void CheckScriptedPathsTask(const std::string& env_name, const ScriptedPathOptions& options);

enum class ScriptedPath { kStraight, kClockwise, kCounterClockwise };
std::string ScriptedPathName(ScriptedPath path);  // "straight" | "clockwise" | "counter-clockwise"

// True when the segment (x0, y0)–(x1, y1) comes closer than `radius` to (cx, cy).
bool SegmentMeetsDisk(double x0, double y0, double x1, double y1, double cx, double cy, double radius);

// The noiseless action the controller takes at (x, y). Straight: full speed along the line to the
// goal. Clockwise / counter-clockwise (as seen from above, x right, y up): while the line to the goal
// meets the disk grown by `margin`, head for the tangent point of that grown disk on the path's
// side, or, once on its edge, one step further along it; then straight to the goal. Full speed
// means the larger coordinate at the action limit, never past the target.
std::array<double, 2> ScriptedAction(const envs::PointMassOptions& task, ScriptedPath path, double margin, double x,
                                     double y);

struct ScriptedPathCounts {
  int64_t episodes[3] = {0, 0, 0};  // by ScriptedPath
  int64_t risky_steps[3] = {0, 0, 0};
  int64_t penalties[3] = {0, 0, 0};
  int64_t rows = 0;
};

// Appends `options.episodes` episodes (fresh resets, seeds derived from `seed`) to `dataset`, each
// following one path drawn at random (straight with probability straight_share), with the
// environment's penalties; rows, infos and timeouts as CollectReplayBuffer writes them, and the
// recipe in the metadata (scripted_*). An error unless `env_name` is risky-pointmass.
ScriptedPathCounts AppendScriptedPaths(data::OfflineDataset& dataset, const std::string& env_name,
                                       core::Config& env_config, const ScriptedPathOptions& options, uint64_t seed);

}  // namespace rsd::agents
