// The paper's published numbers (rs-diffuser-paper.tex, Tables 1-3) as data, so that reports can
// print them beside rsd's own figures and mark which method wins a column in each.
//
//   Table 1: risk-sensitive HalfCheetah / Walker2d / Hopper, CVaR_0.1 and mean per data quality.
//   Table 2: Risky PointMass and Risky Ant, mean / median / CVaR_0.1 / violations, where the
//            violations are totals over the 100 test episodes (BASELINES.md §0, finding 3).
//   Table 3: RS-Diffuser's inference-time risk sweep on HalfCheetah.
//
//   auto row = rsd::eval::PaperResultFor("codac", "risky-pointmass", "");  // row->cvar->mean == -14.7
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace rsd::eval {

struct PaperNumber {
  double mean = 0, std = 0;
};

// One method's published row for one task; a metric the table does not give is empty.
struct PaperResult {
  std::optional<PaperNumber> mean, median, cvar;
  std::optional<PaperNumber> violations_per_100_episodes;  // navigation only
};

// The algorithms in the paper's tables, by rsd's --algo names, in the tables' row order.
const std::vector<std::string>& PaperAlgorithms();

// Tables 1-2: the row of `algo` (rsd's --algo name) on `env` with data `quality` (medium, expert,
// mixed; ignored for the navigation tasks); empty when the paper has none.
std::optional<PaperResult> PaperResultFor(const std::string& algo, const std::string& env, const std::string& quality);

// Table 3: RS-Diffuser on `env` (only risky-halfcheetah has one) under inference risk `risk`
// ("cvar:0.05", "var:0.2", …); empty when the paper has none.
std::optional<PaperResult> PaperRiskSweepFor(const std::string& env, const std::string& quality,
                                             const std::string& risk);

// "−14.7 ± 2.4" with the paper's own number of decimals (`digits`) and a real minus sign.
std::string FormatPaperNumber(const PaperNumber& n, int digits);

}  // namespace rsd::eval
