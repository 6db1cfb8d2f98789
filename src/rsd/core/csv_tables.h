// The two CSV layouts rsd reads from users: action rows (`rsd env replay --actions`) and plans
// (`rsd plan --score`, the layout `rsd plan` writes). Parsing is separate from the commands so the
// fuzz harnesses (fuzz/) reach exactly what the commands run. Every error names the source, the
// line and what the layout expects.
//
//   auto actions = rsd::core::ParseActionRows(text, /*act_dim=*/2, "acts.csv", "risky-pointmass");
//   rsd::core::PlanTable plans = rsd::core::ParsePlanCsv(text, /*frames=*/33, /*dim=*/4, "plans.csv");
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace rsd::core {

// One action per line, `act_dim` comma-separated numbers; blank lines, lines starting with '#',
// and a first line starting with a letter (a header) are skipped. `env_name` is for messages.
std::vector<std::vector<double>> ParseActionRows(std::string_view text, int act_dim, const std::string& source,
                                                 const std::string& env_name);

// Plans with columns plan, frame, s0 … s{dim−1} (other columns ignored), any row order. Plan ids are
// sorted; every plan must hold frames 0 … frames−1 exactly once.
struct PlanTable {
  int64_t plans = 0, frames = 0, dim = 0;
  std::vector<float> values;  // [plans * frames * dim] row-major, raw units
};
PlanTable ParsePlanCsv(std::string_view text, int64_t frames, int64_t dim, const std::string& source);

}  // namespace rsd::core
