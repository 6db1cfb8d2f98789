// `rsd env replay`: steps an environment through a given action sequence and writes one row per
// step, so dynamics can be debugged and compared step by step with another implementation.
#include <fstream>
#include <iostream>
#include <sstream>

#include "rsd/cli/commands.h"
#include "rsd/core/atomic_file.h"
#include "rsd/core/config.h"
#include "rsd/core/csv_tables.h"
#include "rsd/core/error.h"
#include "rsd/core/text.h"
#include "rsd/envs/env.h"

namespace rsd::cli {
namespace {

struct ReplayArgs {
  std::string env;
  uint64_t seed = 0;
  std::string actions;
  std::string init;
  std::string out;
  std::string model_xml;
  std::vector<std::string> sets;
};

void RunReplay(const ReplayArgs& args) {
  core::Config config;
  config.Override(args.sets);
  if (!args.model_xml.empty()) config.Override("env.model_xml=" + args.model_xml);
  std::unique_ptr<envs::Env> env = envs::MakeEnv(args.env, config);
  config.CheckAllUsed();
  const envs::EnvSpec spec = env->spec();
  env->Reset(args.seed);
  if (!args.init.empty()) env->SetState(core::ParseNumbers(args.init, "--init"));  // after Reset: keeps its seed
  const std::vector<std::vector<double>> actions =
      core::ParseActionRows(core::ReadFile(args.actions), spec.act_dim, args.actions, spec.name);
  std::string csv = "step";
  for (int d = 0; d < spec.obs_dim; ++d) csv += fmt::format(",obs{}", d);
  csv += ",reward,terminated,truncated,risky,penalized\n";
  int step = 0;
  for (const std::vector<double>& action : actions) {
    const envs::StepResult r = env->Step(action);
    csv += fmt::format("{}", step++);
    for (double v : r.obs) csv += fmt::format(",{:.10g}", v);
    csv += fmt::format(",{:.10g},{},{},{},{}\n", r.reward, int(r.terminated), int(r.truncated),
                       int(r.risky), int(r.penalized));
    if (r.terminated || r.truncated) break;
  }
  if (args.out.empty()) {
    std::cout << csv;
  } else {
    core::WriteFileAtomic(args.out, csv);
    std::cout << fmt::format("{} steps written to {}\n", step, args.out);
  }
}

}  // namespace

void RegisterEnvCommands(CLI::App& app, CommandRegistry& commands) {
  CLI::App* env = app.add_subcommand("env", "Benchmark environments");
  env->require_subcommand(1);
  auto args = std::make_shared<ReplayArgs>();
  CLI::App* replay = env->add_subcommand("replay", "Step an environment through an action CSV, one row per step");
  replay->add_option("--env", args->env, "environment name (e.g. risky-pointmass)")->required();
  replay->add_option("--seed", args->seed, "reset seed (start state and penalty draws)")->default_val(0);
  replay->add_option("--actions", args->actions, "CSV file: one action per line")->required();
  replay->add_option("--init", args->init,
                     "start state instead of the seeded reset: x,y for PointMass; qpos then qvel for MuJoCo robots");
  replay->add_option("--model-xml", args->model_xml, "MJCF model with the robot's joint layout (MuJoCo envs)");
  replay->add_option("--set", args->sets, "environment setting env.key=value (repeatable)");
  replay->add_option("--out", args->out, "write the rows to this CSV (default: stdout)");
  commands.Add(replay, [args] { RunReplay(*args); });
}

}  // namespace rsd::cli
