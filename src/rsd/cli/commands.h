// The subcommands of `rsd`. Each Register* function adds its CLI11 subcommands to the app and the
// action to run when one is selected; main() parses once and runs the selected action inside a
// try block, so every error reaches the user as `error: ...` with exit code 1.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace rsd::cli {

class CommandRegistry {
 public:
  // Runs `action` when `command` was selected on the command line.
  void Add(CLI::App* command, std::function<void()> action) {
    entries_.emplace_back(command, std::move(action));
  }
  void RunSelected() const {
    for (const auto& [command, action] : entries_) {
      if (command->parsed()) action();
    }
  }

 private:
  std::vector<std::pair<CLI::App*, std::function<void()>>> entries_;
};

// The command line `rsd` was started with, as one string (recorded in run directories).
inline std::string& CommandLine() {
  static std::string line;
  return line;
}

void RegisterDataCommands(CLI::App& app, CommandRegistry& commands);
void RegisterEnvCommands(CLI::App& app, CommandRegistry& commands);
void RegisterCollectCommand(CLI::App& app, CommandRegistry& commands);
void RegisterEvalCommand(CLI::App& app, CommandRegistry& commands);
void RegisterBenchCommand(CLI::App& app, CommandRegistry& commands);
void RegisterTrainCommand(CLI::App& app, CommandRegistry& commands);
void RegisterPlanCommand(CLI::App& app, CommandRegistry& commands);
void RegisterActCommand(CLI::App& app, CommandRegistry& commands);

}  // namespace rsd::cli
