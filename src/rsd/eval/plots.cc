#include "rsd/eval/plots.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "rsd/core/atomic_file.h"

namespace rsd::eval {
namespace {

// Runs a gnuplot script; the data lives in files beside it, removed afterwards.
bool RunGnuplot(const std::filesystem::path& png, const std::string& script) {
  if (!GnuplotAvailable()) return false;
  const std::filesystem::path script_path = png.string() + ".gp";
  core::WriteFileAtomic(script_path, script);
  const std::string command = fmt::format("gnuplot '{}' 2>/dev/null", script_path.string());
  const int status = std::system(command.c_str());
  std::error_code ec;
  std::filesystem::remove(script_path, ec);
  return status == 0 && std::filesystem::exists(png);
}

}  // namespace

bool GnuplotAvailable() {
  static const bool available = std::system("command -v gnuplot >/dev/null 2>&1") == 0;
  return available;
}

bool PlotPaths(const std::filesystem::path& png, const std::vector<EpisodeRecord>& episodes,
               const ArenaDrawing& arena, const std::string& title) {
  // Inline data blocks ($paths) keep everything in one script; blank lines separate episodes.
  std::string data = "$paths << EOD\n";
  for (const EpisodeRecord& e : episodes) {
    for (size_t i = 0; i < e.path_x.size(); ++i) data += fmt::format("{:.5f} {:.5f}\n", e.path_x[i], e.path_y[i]);
    data += "\n\n";
  }
  data += "EOD\n";
  const std::string script = data + fmt::format(
      "set terminal pngcairo size 640,640 font ',11'\n"
      "set output '{}'\n"
      "set title '{}' noenhanced\n"
      "set size square\nset xrange [0:1]\nset yrange [0:1]\n"
      "set object 1 circle at {},{} size {} fc rgb '#f4a6a6' fs solid 0.5 noborder back\n"
      "set label 1 'goal' at {},{} offset 1,1\n"
      "plot $paths using 1:2 with lines lc rgb '#1f5fa8' lw 1 notitle, "
      "'+' using ({}):({}) with points pt 7 ps 2 lc rgb '#2a9d3a' notitle\n",
      png.string(), title, arena.disk_x, arena.disk_y, arena.disk_radius, arena.goal_x, arena.goal_y,
      arena.goal_x, arena.goal_y);
  return RunGnuplot(png, script);
}

bool PlotReturnHistogram(const std::filesystem::path& png, const std::vector<double>& returns,
                         const std::string& title) {
  std::string data = "$returns << EOD\n";
  double lo = returns.empty() ? 0 : returns.front(), hi = lo;
  for (double r : returns) {
    data += fmt::format("{:.5f}\n", r);
    lo = std::min(lo, r);
    hi = std::max(hi, r);
  }
  data += "EOD\n";
  const double width = hi > lo ? (hi - lo) / 30.0 : 1.0;
  const std::string script = data + fmt::format(
      "set terminal pngcairo size 640,400 font ',11'\n"
      "set output '{}'\n"
      "set title '{}' noenhanced\n"
      "set xlabel 'episode return'\nset ylabel 'episodes'\n"
      "bin(x) = {} * floor(x / {}) + {} / 2.0\n"
      "set boxwidth {}\nset style fill solid 0.7\n"
      "plot $returns using (bin($1)):(1.0) smooth frequency with boxes lc rgb '#1f5fa8' notitle\n",
      png.string(), title, width, width, width, width * 0.9);
  return RunGnuplot(png, script);
}

bool PlotRiskReturn(const std::filesystem::path& png, const std::vector<RiskReturnPoint>& points,
                    const std::string& title) {
  // Columns: mean, CVaR, mean std, CVaR std, label. Ours and the paper's in separate blocks.
  std::string data;
  for (const bool paper : {false, true}) {
    data += paper ? "$paper << EOD\n" : "$ours << EOD\n";
    bool any = false;
    for (const RiskReturnPoint& p : points) {
      if (p.paper != paper) continue;
      std::string label = p.label;
      std::replace(label.begin(), label.end(), '"', '\'');
      data += fmt::format("{:.6g} {:.6g} {:.6g} {:.6g} \"{}\"\n", p.mean, p.cvar, p.mean_std, p.cvar_std, label);
      any = true;
    }
    if (!any) data += "NaN NaN 0 0 \"\"\n";  // gnuplot refuses an empty block
    data += "EOD\n";
  }
  // gnuplot's single-quoted strings write a quote as two.
  std::string quoted_title;
  for (char ch : title) quoted_title += ch == '\'' ? std::string("''") : std::string(1, ch);
  const std::string script = data + fmt::format(
      "set terminal pngcairo size 720,560 font ',11'\n"
      "set output '{}'\n"
      "set title '{}' noenhanced\n"
      "set xlabel 'mean episode return (higher is better)'\nset ylabel 'CVaR_{{0.1}} of episode returns (higher is safer)'\n"
      "set key bottom right\nset grid\nset offsets graph 0.08, graph 0.08, graph 0.08, graph 0.08\n"
      "plot $ours using 1:2:3:4 with xyerrorbars pt 7 ps 1.5 lc rgb '#1f5fa8' title 'rsd (mean ± std over seeds)', "
      "$ours using 1:2:5 with labels offset 0.8,0.8 left noenhanced notitle, "
      "$paper using 1:2 with points pt 6 ps 1.5 lc rgb '#888888' title \"paper's table\", "
      "$paper using 1:2:5 with labels offset 0.8,-0.8 left noenhanced tc rgb '#888888' notitle\n",
      png.string(), quoted_title);
  return RunGnuplot(png, script);
}

}  // namespace rsd::eval
