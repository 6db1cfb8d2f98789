// `rsd act`: the action a trained run takes in one state, as JSON — for any algorithm. RS-Diffuser
// plans with the run's preset (and --risk / --scale); a baseline acts with its deterministic actor.
//
//   rsd act --run runs/pm --obs "0.8,0.8,0.1,0.1" --risk cvar:0.1
//   {"algo":"rs-diffuser","seed":0,"risk":"cvar:0.1","action":[-0.1,-0.04]}
#include <torch/torch.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "rsd/agents/trained_agent.h"
#include "rsd/cli/commands.h"
#include "rsd/core/error.h"
#include "rsd/core/text.h"
#include "rsd/nn/runtime.h"

namespace rsd::cli {
namespace {

struct ActArgs {
  std::string run, obs, risk;
  double scale = 0;
  bool scale_given = false;
  int64_t seed = -1;  // −1: the run's first trained seed
  uint64_t inference_seed = 0;
};

void RunAct(const ActArgs& args) {
  nn::ConfigureRuntime(1);
  agents::TrainedAgent agent = agents::TrainedAgent::Load(args.run, args.seed);
  const std::vector<double> values = core::ParseNumbers(args.obs, "--obs");
  RSD_CHECK(static_cast<int64_t>(values.size()) == agent.obs_dim(), "--obs has {} values; this run's observations have {}",
            values.size(), agent.obs_dim());
  if (!args.risk.empty()) agent.SetRisk(args.risk);
  if (args.scale_given) agent.SetScale(args.scale);
  agent.SetInferenceSeed(args.inference_seed);
  const at::Tensor obs = torch::tensor(values, torch::kFloat64).to(torch::kFloat32).unsqueeze(0);
  const at::Tensor a = agent.Act(obs).to(torch::kFloat64).contiguous();
  nlohmann::json out = {{"algo", agent.algo()}, {"seed", agent.seed()}, {"risk", agent.risk()}};
  if (agent.algo() == "rs-diffuser") out["scale"] = agent.scale();
  out["action"] = std::vector<double>(a.data_ptr<double>(), a.data_ptr<double>() + a.numel());
  std::cout << out.dump() << "\n";
}

}  // namespace

void RegisterActCommand(CLI::App& app, CommandRegistry& commands) {
  auto args = std::make_shared<ActArgs>();
  CLI::App* cmd = app.add_subcommand("act", "The action a trained run takes in one state (JSON), any algorithm");
  cmd->add_option("--run", args->run, "run directory (runs/NAME)")->required();
  cmd->add_option("--obs", args->obs, "observation, comma-separated (e.g. 0.8,0.8,0.1,0.1)")->required();
  cmd->add_option("--risk", args->risk, "RS-Diffuser: risk spec (default: the run's plan.risk)");
  cmd->add_option("--scale", args->scale, "RS-Diffuser: guidance scale w (default: the run's plan.scale)");
  cmd->add_option("--seed", args->seed, "which trained seed (default: the first)");
  cmd->add_option("--inference-seed", args->inference_seed, "RS-Diffuser: seed of the sampler's noise")->default_val(0);
  commands.Add(cmd, [args, cmd] {
    args->scale_given = cmd->count("--scale") > 0;
    RunAct(*args);
  });
}

}  // namespace rsd::cli
