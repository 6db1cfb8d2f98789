// rsd: risk-sensitive offline RL with diffusion planning. One program, one subcommand per task.
#include <CLI/CLI.hpp>
#include <c10/util/Exception.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <exception>

#include "rsd/cli/commands.h"
#include "rsd/cli/portable_kernels.h"
#include "rsd/core/error.h"
#include "rsd/core/log.h"

int main(int argc, char** argv) {
  rsd::cli::RestartOnPortableKernelsIfCollecting(argc, argv);  // datasets with the same bits everywhere
  CLI::App app{"rsd: risk-sensitive offline RL with diffusion planning (RS-Diffuser)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("rsd ") + RSD_VERSION);
  int verbosity = 1;
  app.add_option("-v,--verbosity", verbosity, "0 warnings only, 1 info, 2 debug")->default_val(1);

  rsd::cli::CommandRegistry commands;
  rsd::cli::RegisterDataCommands(app, commands);
  rsd::cli::RegisterTrainCommand(app, commands);
  rsd::cli::RegisterPlanCommand(app, commands);
  rsd::cli::RegisterActCommand(app, commands);
  rsd::cli::RegisterEnvCommands(app, commands);
  rsd::cli::RegisterCollectCommand(app, commands);
  rsd::cli::RegisterEvalCommand(app, commands);
  rsd::cli::RegisterBenchCommand(app, commands);
  rsd::cli::RegisterSuiteCommands(app, commands);
  rsd::cli::RegisterExportCommand(app, commands);
  rsd::cli::CommandLine() = "rsd";
  for (int i = 1; i < argc; ++i) {
    rsd::cli::CommandLine() += std::string(" ") + argv[i];
    rsd::cli::CommandArguments().emplace_back(argv[i]);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    rsd::core::InitLogging(verbosity);
    commands.RunSelected();
  } catch (const c10::Error& e) {
    // A LibTorch failure rsd did not anticipate: its message without the C++ backtrace.
    std::fprintf(stderr, "error: %s\n", e.what_without_backtrace());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
