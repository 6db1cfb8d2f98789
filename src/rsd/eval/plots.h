// Pictures for reports, drawn by gnuplot (Debian's gnuplot-nox, pngcairo terminal): evaluation
// paths over the PointMass arena with the risky disk and the goal, and histograms of episode
// returns. When gnuplot is missing the functions return false and the report says so instead.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "rsd/eval/rollout.h"

namespace rsd::eval {

struct ArenaDrawing {
  double disk_x = 0.5, disk_y = 0.5, disk_radius = 0.3;
  double goal_x = 0.1, goal_y = 0.1;
};

bool GnuplotAvailable();
bool PlotPaths(const std::filesystem::path& png, const std::vector<EpisodeRecord>& episodes,
               const ArenaDrawing& arena, const std::string& title);
// One method's place on the risk-return plane: its mean return against its CVaR_0.1, with error
// bars (std over seeds). `paper` points are drawn hollow, in grey.
struct RiskReturnPoint {
  std::string label;
  double mean = 0, mean_std = 0, cvar = 0, cvar_std = 0;
  bool paper = false;
};
bool PlotRiskReturn(const std::filesystem::path& png, const std::vector<RiskReturnPoint>& points,
                    const std::string& title);
bool PlotReturnHistogram(const std::filesystem::path& png, const std::vector<double>& returns,
                         const std::string& title);

}  // namespace rsd::eval
