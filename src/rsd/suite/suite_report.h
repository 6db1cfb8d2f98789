// `rsd suite report`: the paper's tables from a suite's finished cells.
//
//   tables.md    Table 1 (locomotion: CVaR_0.1 and mean per robot × quality), Table 2 (navigation:
//                mean, median, CVaR_0.1, violations per episode and per 100 episodes), Table 3
//                (RS-Diffuser's risk sweep), each cell mean ± std over seeds with the paper's value
//                beside it and the best per column in bold; the protocol; what each cell cost.
//   tables.json  every row with its per-seed values (what the markdown was made from)
//   tables.csv   the same, one line per row × metric
//   plots/<task>-<quality>.png   CVaR_0.1 against mean, one point per method (gnuplot)
#pragma once

#include <filesystem>
#include <vector>

namespace rsd::suite {

struct SuiteReportFiles {
  std::filesystem::path markdown, json, csv;
  std::vector<std::filesystem::path> plots;
  int cells_found = 0, cells_total = 0;
};

// Reads <out>/suite.toml and every finished cell under <out>/cells; writes the files above into
// <out>. Cells not finished yet appear as missing seeds, never as zeros.
SuiteReportFiles WriteSuiteReport(const std::filesystem::path& out);

}  // namespace rsd::suite
