#include "rsd/eval/plots.h"

#include <fmt/format.h>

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

}  // namespace rsd::eval
