#include "rsd/suite/suite_export.h"

#include <sstream>
#include <string>
#include <vector>

#include "rsd/core/atomic_file.h"
#include "rsd/core/error.h"
#include "rsd/suite/suite_lock.h"
#include "rsd/suite/suite_runner.h"
#include "rsd/suite/suite_spec.h"

namespace fs = std::filesystem;

namespace rsd::suite {
namespace {

// A cell's records, relative to its folder: the small files the report and a reader need. The
// trained weights (seed_<n>/) and logs stay behind.
std::vector<fs::path> CellRecords(const fs::path& cell) {
  std::vector<fs::path> records;
  for (const char* name : {"train.json", "dataset.json", "config.toml", "commands.txt"}) {
    if (fs::is_regular_file(cell / name)) records.emplace_back(name);
  }
  if (fs::is_directory(cell / "eval")) {
    for (const auto& entry : fs::recursive_directory_iterator(cell / "eval")) {
      if (entry.is_regular_file() && entry.path().extension() == ".json") {
        records.push_back(fs::relative(entry.path(), cell));
      }
    }
  }
  records.emplace_back("cell.json");  // last: a cell counts as finished only once the rest is there
  return records;
}

// Every file under <root>/presets, relative to root.
std::vector<fs::path> Presets(const fs::path& root) {
  std::vector<fs::path> presets;
  if (!fs::is_directory(root / "presets")) return presets;
  for (const auto& entry : fs::recursive_directory_iterator(root / "presets")) {
    if (entry.is_regular_file()) presets.push_back(fs::relative(entry.path(), root));
  }
  return presets;
}

// A suite file's text without blank lines, whole-line comments and its diagnostic settings
// (`[protocol] calibration = …` and `guidance_scales = […]`, each on one line): turning a
// diagnostic on changes no cell's training or table evaluation, so a folder exported before it
// merges with one after.
std::string WithoutDiagnosticSettings(const std::string& text) {
  std::string kept;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const size_t start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos || line[start] == '#') continue;
    const size_t equals = line.find('=', start);
    std::string key = equals == std::string::npos ? "" : line.substr(start, equals - start);
    key.erase(key.find_last_not_of(" \t") + 1);  // `calibration = true`: the key before the '='
    if (key != "calibration" && key != "guidance_scales") kept += line + "\n";
  }
  return kept;
}

// Two finished cells hold the same training run when their train.json (its wall and CPU
// seconds, written once when training ends) are identical; cells from two machines never are.
bool SameTrainingRun(const fs::path& a, const fs::path& b) {
  return fs::is_regular_file(a / "train.json") && fs::is_regular_file(b / "train.json") &&
         core::ReadFile(a / "train.json") == core::ReadFile(b / "train.json");
}

void Copy(const fs::path& from, const fs::path& to) {
  core::CreateDirectories(to.parent_path());
  core::WriteFileAtomic(to, core::ReadFile(from));
}

}  // namespace

SuiteExportSummary ExportSuite(const fs::path& from, const fs::path& to) {
  RSD_CHECK(fs::is_regular_file(from / "suite.toml"),
            "{} holds no suite.toml: export a folder that `rsd suite run` (or `rsd suite export`) wrote",
            from.string());
  std::error_code ec;
  RSD_CHECK(!fs::equivalent(from, to, ec), "{} and {} are the same folder: export into another one", from.string(),
            to.string());
  const std::string suite_text = core::ReadFile(from / "suite.toml");
  const SuiteSpec spec = ParseSuite(suite_text, (from / "suite.toml").string());

  // Every refusal before the first write, so a refused export leaves TO as it was.
  if (fs::exists(to / "suite.toml")) {
    RSD_CHECK(WithoutDiagnosticSettings(core::ReadFile(to / "suite.toml")) == WithoutDiagnosticSettings(suite_text),
              "{} and {} were made by different suite files (their suite.toml differ): export into a new folder, or "
              "run the suite under one name", from.string(), to.string());
  }
  const std::vector<fs::path> presets = Presets(from);
  for (const fs::path& p : presets) {
    RSD_CHECK(!fs::exists(to / p) || core::ReadFile(to / p) == core::ReadFile(from / p),
              "preset {} differs between {} and {}: their cells were trained on different settings; export into a "
              "new folder", p.string(), from.string(), to.string());
  }

  SuiteLock lock(to);
  core::WriteFileAtomic(to / "suite.toml", suite_text);
  for (const fs::path& p : presets) {
    if (!fs::exists(to / p)) Copy(from / p, to / p);
  }
  SuiteExportSummary summary;
  for (const SuiteCell& c : SuiteCells(spec)) {
    if (!CellFinished(from, c)) {
      ++summary.unfinished;
      continue;
    }
    const fs::path source = CellDir(from, c), target = CellDir(to, c);
    if (CellFinished(to, c)) {
      ++summary.kept;
      if (SameTrainingRun(source, target)) {
        bool added = false;
        for (const fs::path& record : CellRecords(source)) {
          if (record == "cell.json" || fs::exists(target / record)) continue;
          Copy(source / record, target / record);
          added = true;
        }
        if (added) {
          Copy(source / "cell.json", target / "cell.json");
          ++summary.updated;
        }
      }
      continue;
    }
    for (const fs::path& record : CellRecords(source)) Copy(source / record, target / record);
    ++summary.copied;
  }
  summary.report = WriteSuiteReport(to);
  return summary;
}

}  // namespace rsd::suite
