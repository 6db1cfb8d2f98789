// `rsd suite export FROM TO`: a suite's results without its weights — what to commit beside a
// table, and what another machine continues from.
//
// Copies from FROM (a folder `rsd suite run` or this export wrote) into TO: suite.toml, the frozen
// presets (presets/**), and for every finished cell its records — cell.json, train.json,
// dataset.json, config.toml, commands.txt and eval/**/*.json — never checkpoints, logs or
// per-episode CSVs. Then writes the report (tables.md, .json, .csv, plots) in TO. The report reads
// only these records, so TO's tables are FROM's, and anyone can re-check a number from them.
//
// Merging: cells already finished in TO are kept as they are (nothing is overwritten), so exports
// from several machines or sessions add up in one folder. One exception: when FROM's cell is the
// same training run as TO's (identical train.json) and has records TO lacks — the critic's
// calibration, checked after the cell was exported — those are added and its cell.json updated; `rsd suite run FILE --out TO` then treats
// those cells as done and computes the rest from the same presets. Refused, before anything is
// written: FROM without suite.toml, FROM and TO made by different suite files (they may differ in
// comments and `[protocol] calibration`, which change no cell; TO then takes FROM's file), or a preset that
// differs between them (cells trained on different settings must not share a table).
#pragma once

#include <filesystem>

#include "rsd/suite/suite_report.h"

namespace rsd::suite {

struct SuiteExportSummary {
  int copied = 0;      // finished cells copied into TO
  int kept = 0;        // finished in FROM, already finished in TO: left as they were
  int updated = 0;     // of those, the same training run, with records TO lacked: those added
  int unfinished = 0;  // not finished in FROM: nothing copied
  SuiteReportFiles report;
};

SuiteExportSummary ExportSuite(const std::filesystem::path& from, const std::filesystem::path& to);

}  // namespace rsd::suite
