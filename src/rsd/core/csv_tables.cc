#include "rsd/core/csv_tables.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <sstream>

#include "rsd/core/error.h"
#include "rsd/core/text.h"

namespace rsd::core {

std::vector<std::vector<double>> ParseActionRows(std::string_view text, int act_dim, const std::string& source,
                                                 const std::string& env_name) {
  std::istringstream lines{std::string(text)};
  std::vector<std::vector<double>> rows;
  std::string line;
  for (int line_number = 1; std::getline(lines, line); ++line_number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#' || (line_number == 1 && std::isalpha(static_cast<unsigned char>(line[0])))) {
      continue;  // blank lines, comments and a header row
    }
    rows.push_back(ParseNumbers(line, fmt::format("{} line {}", source, line_number)));
    RSD_CHECK(static_cast<int>(rows.back().size()) == act_dim, "{} line {}: {} values, but {} takes {} actions per step",
              source, line_number, rows.back().size(), env_name, act_dim);
  }
  return rows;
}

PlanTable ParsePlanCsv(std::string_view text, int64_t frames, int64_t dim, const std::string& source) {
  std::istringstream lines{std::string(text)};
  std::string line;
  RSD_CHECK(static_cast<bool>(std::getline(lines, line)), "{} is empty; expected a header plan,frame,s0,…", source);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<std::string> header = SplitList(line);
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    RSD_CHECK(it != header.end(), "{} has no column '{}'; the header must hold plan, frame and s0 … s{}", source, name,
              dim - 1);
    return static_cast<size_t>(it - header.begin());
  };
  const size_t plan_col = column("plan"), frame_col = column("frame");
  std::vector<size_t> state_cols;
  for (int64_t d = 0; d < dim; ++d) state_cols.push_back(column(fmt::format("s{}", d)));
  // An id must be a whole number that an int64 holds exactly (a float cast outside that range is
  // undefined behaviour, and 1e300 is no plan id anyway).
  const auto whole = [&](double value, const char* what, int line_number) {
    RSD_CHECK(std::isfinite(value) && value == std::floor(value) && std::abs(value) < 9.0e15,
              "{} line {}: {} must be a whole number, got {}", source, line_number, what, value);
    return static_cast<int64_t>(value);
  };
  std::map<int64_t, std::map<int64_t, std::vector<float>>> plans;  // plan → frame → state
  for (int line_number = 2; std::getline(lines, line); ++line_number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<double> v = ParseNumbers(line, fmt::format("{} line {}", source, line_number));
    RSD_CHECK(v.size() == header.size(), "{} line {}: {} values, the header has {}", source, line_number, v.size(),
              header.size());
    const int64_t plan = whole(v[plan_col], "plan", line_number);
    const int64_t frame = whole(v[frame_col], "frame", line_number);
    RSD_CHECK(frame >= 0 && frame < frames, "{} line {}: frame {} is outside the model's frames 0 … {}", source,
              line_number, frame, frames - 1);
    std::vector<float>& state = plans[plan][frame];
    RSD_CHECK(state.empty(), "{} line {}: plan {} frame {} appears twice", source, line_number, plan, frame);
    for (size_t c : state_cols) state.push_back(static_cast<float>(v[c]));
  }
  RSD_CHECK(!plans.empty(), "{} holds no plans", source);
  PlanTable table;
  table.plans = static_cast<int64_t>(plans.size());
  table.frames = frames;
  table.dim = dim;
  table.values.reserve(static_cast<size_t>(table.plans * frames * dim));
  for (const auto& [id, by_frame] : plans) {
    RSD_CHECK(static_cast<int64_t>(by_frame.size()) == frames,
              "{}: plan {} has {} frames, but the model plans frames 0 … {}", source, id, by_frame.size(), frames - 1);
    for (const auto& [f, state] : by_frame) table.values.insert(table.values.end(), state.begin(), state.end());
  }
  return table;
}

}  // namespace rsd::core
