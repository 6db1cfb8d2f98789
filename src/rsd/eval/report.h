// The run report: report.md in the run directory, rebuilt from what the run holds — the resolved
// config, the dataset's provenance (dataset.json), every evaluation (eval/*.json) as the paper's
// table and risk sweep, the pictures, and the exact commands that produced them (commands.txt).
//
//   rsd::eval::WriteRunReport("runs/pointmass");
#pragma once

#include <filesystem>
#include <string>

namespace rsd::eval {

// Navigation tasks (PointMass, Ant) end at a goal; the locomotion robots' only termination is a fall.
bool IsNavigation(const std::string& env);

// Appends one command line to <run>/commands.txt.
void RecordCommand(const std::filesystem::path& run, int argc, char** argv);
void RecordCommand(const std::filesystem::path& run, const std::string& command);

// "cvar:0.1" → "cvar_0.1": a file-name-safe form of a risk spec.
std::string RiskFileStem(const std::string& risk);

// Writes <run>/report.md atomically and returns its path.
std::filesystem::path WriteRunReport(const std::filesystem::path& run);

}  // namespace rsd::eval
