#include "rsd/eval/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "rsd/core/atomic_file.h"
#include "rsd/eval/paper_tables.h"

namespace fs = std::filesystem;

namespace rsd::eval {
namespace {


// The paper's row for the run's algorithm and task (Tables 1-2, eval/paper_tables.h), empty when
// it has none. Locomotion tables give mean and CVaR_0.1 only; the navigation violations are totals
// over the 100 test episodes (BASELINES.md §0, finding 3).
std::string PaperReportRow(const std::string& algo, const std::string& env, const std::string& quality) {
  const std::optional<PaperResult> r = PaperResultFor(algo, env, quality);
  if (!r) return "";
  const int digits = IsNavigation(env) ? 1 : 0;
  const auto cell = [digits](const std::optional<PaperNumber>& n) {
    return n ? FormatPaperNumber(*n, digits) : std::string();
  };
  const std::string name = algo == "rs-diffuser" ? "RS-Diffuser" : algo;
  const std::string data = IsNavigation(env) ? "" : fmt::format(" ({}, D4RL data)", quality);
  const std::string violations =
      r->violations_per_100_episodes ? cell(r->violations_per_100_episodes) + " per 100 episodes" : "";
  return fmt::format("| paper {}{} | | {} | {} | {} | {} | | | |\n", name, data, cell(r->mean), cell(r->median),
                     cell(r->cvar), violations);
}

}  // namespace

namespace {

std::string Cell(const nlohmann::json& spread, int digits) {
  return fmt::format("{:.{}f} ± {:.{}f}", spread.at("mean").get<double>(), digits,
                     spread.at("std").get<double>(), digits);
}

// How the plans were made: sampler and steps, candidates and the critic that ranked them, actions
// run per plan. Evaluations written before a key existed leave it out.
std::string InferenceCell(const nlohmann::json& e) {
  const std::string algo = e.value("algo", std::string("rs-diffuser"));
  if (algo == "diffusion-ql") {
    // `options` lists the run's "dql.key=value" assignments.
    std::string candidates = "50";
    for (const auto& option : e.value("options", nlohmann::json::array())) {
      const std::string text = option.get<std::string>();
      if (text.rfind("dql.candidates=", 0) == 0) candidates = text.substr(15);
    }
    return candidates == "1" ? "diffusion-ql, one sample" : "diffusion-ql, " + candidates + " samples, one drawn by softmax(Q)";
  }
  if (algo == "udac") return "UDAC (reconstructed), one behaviour sample + perturbation";
  if (algo != "rs-diffuser") return algo + ", deterministic actor";
  std::string cell;
  if (e.contains("sampler")) {
    cell = fmt::format("{} {} steps", e.at("sampler").value("kind", std::string()), e.at("sampler").value("steps", 0));
  }
  const int candidates = e.value("candidates", 1);
  if (candidates > 1) {
    cell += fmt::format(", {} candidates", candidates);
    if (e.contains("ranking_critic_kind")) cell += " by " + e.at("ranking_critic_kind").get<std::string>();
  }
  if (e.value("execute", 1) > 1) cell += fmt::format(", {} actions per plan", e.at("execute").get<int>());
  return cell;
}

}  // namespace

bool IsNavigation(const std::string& env) { return env == "risky-pointmass" || env == "risky-ant"; }

void RecordCommand(const fs::path& run, const std::string& command) {
  core::CreateDirectories(run);
  std::ofstream out(run / "commands.txt", std::ios::app);
  out << command << "\n";
}

void RecordCommand(const fs::path& run, int argc, char** argv) {
  std::string line = "rsd";
  for (int i = 1; i < argc; ++i) line += std::string(" ") + argv[i];
  RecordCommand(run, line);
}

std::string RiskFileStem(const std::string& risk) {
  std::string stem = risk;
  std::replace(stem.begin(), stem.end(), ':', '_');
  return stem;
}

// The critic-calibration table, one row per risk that `rsd eval --calibration` checked
// (eval/calibration/<risk>.json); empty when none was.
std::string CalibrationSection(const fs::path& run) {
  const fs::path dir = run / "eval" / "calibration";
  if (!fs::is_directory(dir)) return "";
  std::vector<nlohmann::json> rows;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == ".json") rows.push_back(nlohmann::json::parse(core::ReadFile(entry.path())));
  }
  if (rows.empty()) return "";
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) {
    return a.at("risk").template get<std::string>() < b.at("risk").template get<std::string>();
  });
  std::string md =
      "## Critic calibration\n\n"
      "The critic's predicted return quantiles of each chosen plan against the discounted return-to-go that "
      "followed (`rsd eval --calibration`). First decisions: CVaR_0.1 and mean of the pooled predictions against "
      "the realised returns from the start states. Coverage error: mean over τ of |P(G ≤ z_τ) − τ| (0 when "
      "calibrated). Rank correlation: Spearman, each decision's predicted CVaR_0.1 against its G.\n\n"
      "| risk | decisions per seed | CVaR_0.1 predicted | CVaR_0.1 realised | mean predicted | mean realised | "
      "coverage error | rank correlation |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : rows) {
    const auto& a = c.at("aggregate");
    double decisions = 0;
    for (const auto& s : c.at("per_seed")) decisions += s.at("all_decisions").at("decisions").get<double>();
    decisions /= std::max<double>(1.0, static_cast<double>(c.at("per_seed").size()));
    md += fmt::format("| `{}` | {:.0f} | {} | {} | {} | {} | {} | {} |\n", c.at("risk").get<std::string>(), decisions,
                      Cell(a.at("first_decision_predicted_cvar"), 2), Cell(a.at("first_decision_realised_cvar"), 2),
                      Cell(a.at("first_decision_predicted_mean"), 2), Cell(a.at("first_decision_realised_mean"), 2),
                      Cell(a.at("coverage_error"), 3), Cell(a.at("rank_correlation_cvar"), 2));
  }
  return md + "\n";
}

fs::path WriteRunReport(const fs::path& run) {
  std::string md = fmt::format("# Run `{}`\n\n", run.filename().string());

  // The evaluations, in the order of the paper's Table 3 sweep where possible.
  std::vector<nlohmann::json> evals;
  if (fs::is_directory(run / "eval")) {
    for (const auto& entry : fs::directory_iterator(run / "eval")) {
      if (entry.path().extension() == ".json") evals.push_back(nlohmann::json::parse(core::ReadFile(entry.path())));
    }
  }
  std::sort(evals.begin(), evals.end(), [](const auto& a, const auto& b) {
    return a.at("risk").template get<std::string>() < b.at("risk").template get<std::string>();
  });
  if (!evals.empty()) {
    const nlohmann::json& first = evals.front();
    md += fmt::format("Environment `{}`, {} episodes per seed, {} seed(s); each cell is mean ± std over seeds.\n\n",
                      first.at("env").get<std::string>(), first.at("episodes").get<int>(),
                      first.at("aggregate").at("seeds").get<int>());
    // How episodes ended: navigation tasks end at the goal, locomotion robots end by falling.
    const bool navigation = IsNavigation(first.at("env").get<std::string>());
    const char* end_field = navigation ? "goal_reached" : "fell";
    md += fmt::format("| risk | scale | mean | median | CVaR_0.1 | violations | penalties | {} | ms/decision | inference |\n",
                      navigation ? "goal reached" : "fell");
    md += "|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& e : evals) {
      const auto& a = e.at("aggregate");
      md += fmt::format("| `{}` | {} | {} | {} | {} | {} | {} | {} | {:.1f} | {} |\n", e.at("risk").get<std::string>(),
                        e.at("scale").get<double>(), Cell(a.at("mean"), 2), Cell(a.at("median"), 2),
                        Cell(a.at("cvar_0.1"), 2), Cell(a.at("violations"), 2), Cell(a.at("penalties"), 2),
                        Cell(a.at(end_field), 2), e.at("cost").at("ms_per_decision").get<double>(), InferenceCell(e));
    }
    if (fs::exists(run / "dataset.json")) {
      // The behaviour data's own episodes, for comparison (violations and penalties per episode).
      const nlohmann::json d = nlohmann::json::parse(core::ReadFile(run / "dataset.json"));
      const double episodes = std::max<double>(1.0, d.at("episodes").get<double>());
      md += fmt::format("| behaviour data ({} episodes) | | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | | |\n",
                        d.at("episodes").get<int64_t>(), d.at("return_mean").get<double>(),
                        d.at("return_median").get<double>(), d.at("return_cvar_0.1").get<double>(),
                        d.at("violations").get<double>() / episodes, d.at("penalties").get<double>() / episodes);
    }
    std::string quality;
    if (fs::exists(run / "dataset.json")) {
      const nlohmann::json d = nlohmann::json::parse(core::ReadFile(run / "dataset.json"));
      quality = d.value("metadata", nlohmann::json::object()).value("quality", "");
    }
    const std::string algo = first.value("algo", std::string("rs-diffuser"));
    md += PaperReportRow(algo, first.at("env").get<std::string>(), quality);
    md += "\nViolations: steps per episode inside the risky region. Penalties: random penalties fired per episode.\n";
    md += "CVaR_0.1: mean of the lowest 10 % of episode returns (at least one episode).\n\n";
    md += CalibrationSection(run);
    md += "## Pictures\n\n";
    for (const auto& e : evals) {
      const std::string stem = RiskFileStem(e.at("risk").get<std::string>());
      const bool paths = fs::exists(run / "eval" / (stem + "_paths.png"));
      if (paths || fs::exists(run / "eval" / (stem + "_returns.png"))) {
        md += fmt::format("`{}`: {}![returns](eval/{}_returns.png)\n\n", e.at("risk").get<std::string>(),
                          paths ? fmt::format("![paths](eval/{}_paths.png) ", stem) : "", stem);
      } else {
        md += fmt::format("`{}`: no pictures (gnuplot not installed; `scripts/setup-deps.sh` installs it)\n\n",
                          e.at("risk").get<std::string>());
      }
    }
  } else {
    md += "No evaluations yet: run `rsd eval --run " + run.string() + " --env ENV --risk cvar:0.1`.\n\n";
  }

  if (fs::exists(run / "dataset.json")) {
    const nlohmann::json d = nlohmann::json::parse(core::ReadFile(run / "dataset.json"));
    md += "## Dataset\n\n";
    // Runs trained before the per-episode counts were recorded have none (−1).
    const int64_t penalised_episodes = d.value("episodes_with_penalties", int64_t{-1});
    const int64_t risky_episodes = d.value("episodes_with_violations", int64_t{-1});
    md += fmt::format("`{}`: {} transitions, {} episodes; episode return mean {:.2f}, median {:.2f}, CVaR_0.1 {:.2f}; "
                      "{} penalties{}, {} violation steps{}.\n\n",
                      d.at("path").get<std::string>(), d.at("transitions").get<int64_t>(), d.at("episodes").get<int64_t>(),
                      d.at("return_mean").get<double>(), d.at("return_median").get<double>(),
                      d.at("return_cvar_0.1").get<double>(), d.at("penalties").get<int64_t>(),
                      penalised_episodes >= 0 ? fmt::format(" (in {} episodes)", penalised_episodes) : "",
                      d.at("violations").get<int64_t>(),
                      risky_episodes >= 0 ? fmt::format(" (in {} episodes)", risky_episodes) : "");
    if (d.contains("metadata")) {
      md += "| provenance | value |\n|---|---|\n";
      for (const auto& [key, value] : d.at("metadata").items()) {
        std::string v = value.get<std::string>();
        if (v.find('\n') != std::string::npos) continue;  // long config blobs stay in the file
        md += fmt::format("| {} | {} |\n", key, v);
      }
      md += "\n";
    }
  }
  if (fs::exists(run / "config.toml")) {
    md += "## Preset (resolved config)\n\n```toml\n" + core::ReadFile(run / "config.toml") + "```\n\n";
  }
  if (fs::exists(run / "commands.txt")) {
    md += "## Commands\n\n```sh\n" + core::ReadFile(run / "commands.txt") + "```\n";
  }
  const fs::path path = run / "report.md";
  core::WriteFileAtomic(path, md);
  return path;
}

}  // namespace rsd::eval
