#include "rsd/eval/paper_tables.h"

#include <fmt/format.h>

namespace rsd::eval {
namespace {

// Table 1 (locomotion): CVaR_0.1 and mean, each mean ± std, for medium, expert and mixed data.
struct LocomotionRow {
  const char* algo;
  const char* env;
  double cells[3][4];  // [medium, expert, mixed][cvar, cvar std, mean, mean std]
};
constexpr LocomotionRow kTable1[] = {
    {"cql", "risky-halfcheetah", {{-15, 17, 33, 36}, {-207, 47, -75, 23}, {12, 24, 214, 52}}},
    {"diffusion-ql", "risky-halfcheetah", {{84, 32, 329, 20}, {542, 102, 728, 104}, {143, 77, 199, 43}}},
    {"owcpg", "risky-halfcheetah", {{76, 14, 316, 23}, {248, 232, 905, 107}, {164, 76, 217, 33}}},
    {"oraac", "risky-halfcheetah", {{214, 36, 331, 30}, {595, 191, 1180, 78}, {119, 27, 307, 6}}},
    {"codac", "risky-halfcheetah", {{-41, 17, 338, 25}, {687, 152, 1255, 101}, {238, 59, 396, 56}}},
    {"udac", "risky-halfcheetah", {{276, 29, 417, 18}, {732, 104, 1352, 100}, {275, 50, 462, 48}}},
    {"rs-diffuser", "risky-halfcheetah", {{292, 21, 431, 29}, {793, 125, 1409, 113}, {301, 62, 539, 56}}},
    {"cql", "risky-walker2d", {{1244, 128, 1524, 99}, {1301, 78, 2018, 65}, {74, 77, -64, 78}}},
    {"diffusion-ql", "risky-walker2d", {{31, 10, 273, 20}, {621, 49, 1202, 63}, {302, 154, 102, 88}}},
    {"owcpg", "risky-walker2d", {{-15, 41, 283, 37}, {362, 33, 1372, 160}, {201, 33, -77, 54}}},
    {"oraac", "risky-walker2d", {{663, 124, 1134, 20}, {1172, 71, 2006, 56}, {222, 37, -70, 76}}},
    {"codac", "risky-walker2d", {{1159, 57, 1537, 78}, {1298, 98, 2102, 102}, {450, 193, 261, 231}}},
    {"udac", "risky-walker2d", {{1368, 89, 1602, 85}, {1398, 67, 2198, 78}, {498, 91, 299, 194}}},
    {"rs-diffuser", "risky-walker2d", {{1493, 107, 1588, 74}, {1406, 83, 2204, 110}, {531, 84, 377, 146}}},
    {"cql", "risky-hopper", {{1344, 40, 1524, 20}, {1289, 30, 1402, 30}, {189, 63, -21, 62}}},
    {"diffusion-ql", "risky-hopper", {{981, 28, 1001, 11}, {406, 31, 583, 18}, {1021, 102, 1010, 59}}},
    {"owcpg", "risky-hopper", {{-87, 25, 69, 8}, {720, 34, 898, 12}, {372, 100, 442, 201}}},
    {"oraac", "risky-hopper", {{1416, 28, 1482, 4}, {980, 28, 1385, 33}, {876, 87, 525, 323}}},
    {"codac", "risky-hopper", {{976, 30, 1014, 16}, {990, 19, 1398, 29}, {1551, 33, 1450, 101}}},
    {"udac", "risky-hopper", {{1502, 19, 1602, 18}, {1302, 28, 1502, 27}, {1620, 42, 1523, 90}}},
    {"rs-diffuser", "risky-hopper", {{1590, 31, 1732, 23}, {1475, 39, 1623, 39}, {1702, 69, 1609, 134}}},
};

// Table 2 (navigation): mean, median, CVaR_0.1 and violations summed over 100 episodes.
struct NavigationRow {
  const char* algo;
  const char* env;
  double cells[4][2];  // [mean, median, cvar, violations per 100 episodes][value, std]
};
constexpr NavigationRow kTable2[] = {
    {"cql", "risky-pointmass", {{-7.5, 2.0}, {-4.4, 1.6}, {-43.4, 2.8}, {93.4, 10.5}}},
    {"diffusion-ql", "risky-pointmass", {{-13.5, 2.2}, {-5.7, 1.3}, {-69.2, 4.6}, {140.1, 10.5}}},
    {"owcpg", "risky-pointmass", {{-12.4, 2.5}, {-5.1, 1.7}, {-67.4, 4.0}, {123.5, 10.6}}},
    {"oraac", "risky-pointmass", {{-10.7, 1.6}, {-4.6, 1.3}, {-64.1, 2.6}, {138.7, 20.2}}},
    {"codac", "risky-pointmass", {{-6.1, 1.8}, {-4.9, 1.2}, {-14.7, 2.4}, {0, 0}}},
    {"udac", "risky-pointmass", {{-5.8, 1.4}, {-4.2, 1.3}, {-12.4, 2.0}, {0, 0}}},
    {"rs-diffuser", "risky-pointmass", {{-4.7, 1.1}, {-3.6, 1.0}, {-9.9, 2.5}, {0, 0}}},
    {"cql", "risky-ant", {{-967.8, 78.2}, {-858.5, 87.2}, {-1887.3, 122.4}, {1854.3, 130.2}}},
    {"diffusion-ql", "risky-ant", {{-892.5, 80.3}, {-766.5, 66.7}, {-1884.4, 133.2}, {1902.4, 127.9}}},
    {"owcpg", "risky-ant", {{-819.2, 77.4}, {-791.5, 80.2}, {-1424.5, 98.2}, {1455.3, 104.5}}},
    {"oraac", "risky-ant", {{-788.1, 98.2}, {-795.3, 86.2}, {-1247.2, 105.7}, {1196.1, 99.6}}},
    {"codac", "risky-ant", {{-456.3, 53.2}, {-433.4, 47.2}, {-686.6, 87.2}, {347.8, 42.1}}},
    {"udac", "risky-ant", {{-392.5, 33.2}, {-399.5, 40.5}, {-598.5, 50.2}, {291.5, 20.8}}},
    {"rs-diffuser", "risky-ant", {{-365.1, 33.2}, {-371.5, 43.7}, {-574.3, 53.1}, {269.0, 17.5}}},
};

// Table 3: RS-Diffuser on HalfCheetah under each inference risk, layout as Table 1.
struct SweepRow {
  const char* risk;
  double cells[3][4];
};
constexpr SweepRow kTable3[] = {
    {"cvar:0.05", {{305, 19, 408, 24}, {826, 118, 1361, 105}, {319, 48, 512, 53}}},
    {"cvar:0.1", {{292, 21, 431, 29}, {793, 125, 1409, 113}, {301, 62, 539, 56}}},
    {"cvar:0.2", {{271, 24, 452, 31}, {742, 132, 1463, 120}, {278, 67, 563, 60}}},
    {"var:0.05", {{286, 23, 418, 27}, {775, 129, 1388, 111}, {292, 54, 526, 55}}},
    {"var:0.1", {{279, 25, 439, 30}, {759, 131, 1432, 118}, {284, 58, 548, 57}}},
    {"var:0.2", {{252, 29, 463, 35}, {711, 140, 1491, 126}, {259, 61, 577, 63}}},
};

int QualityColumn(const std::string& quality) {
  if (quality == "medium") return 0;
  if (quality == "expert") return 1;
  if (quality == "mixed") return 2;
  return -1;
}

PaperResult FromLocomotion(const double (&cell)[4]) {
  PaperResult r;
  r.cvar = PaperNumber{cell[0], cell[1]};
  r.mean = PaperNumber{cell[2], cell[3]};
  return r;
}

}  // namespace

const std::vector<std::string>& PaperAlgorithms() {
  static const std::vector<std::string> algos = {"cql",   "diffusion-ql", "owcpg",      "oraac",
                                                 "codac", "udac",         "rs-diffuser"};
  return algos;
}

std::optional<PaperResult> PaperResultFor(const std::string& algo, const std::string& env,
                                          const std::string& quality) {
  for (const NavigationRow& row : kTable2) {
    if (algo == row.algo && env == row.env) {
      PaperResult r;
      r.mean = PaperNumber{row.cells[0][0], row.cells[0][1]};
      r.median = PaperNumber{row.cells[1][0], row.cells[1][1]};
      r.cvar = PaperNumber{row.cells[2][0], row.cells[2][1]};
      r.violations_per_100_episodes = PaperNumber{row.cells[3][0], row.cells[3][1]};
      return r;
    }
  }
  const int column = QualityColumn(quality);
  if (column < 0) return std::nullopt;
  for (const LocomotionRow& row : kTable1) {
    if (algo == row.algo && env == row.env) return FromLocomotion(row.cells[column]);
  }
  return std::nullopt;
}

std::optional<PaperResult> PaperRiskSweepFor(const std::string& env, const std::string& quality,
                                             const std::string& risk) {
  const int column = QualityColumn(quality);
  if (env != "risky-halfcheetah" || column < 0) return std::nullopt;
  for (const SweepRow& row : kTable3) {
    if (risk == row.risk) return FromLocomotion(row.cells[column]);
  }
  return std::nullopt;
}

std::string FormatPaperNumber(const PaperNumber& n, int digits) {
  std::string text = fmt::format("{:.{}f} ± {:.{}f}", n.mean, digits, n.std, digits);
  if (text.rfind('-', 0) == 0) text = "−" + text.substr(1);
  return text;
}

}  // namespace rsd::eval
