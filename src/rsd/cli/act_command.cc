// `rsd act`: the action a trained run takes in one state, as JSON — for any algorithm. RS-Diffuser
// plans with the run's preset (and --risk / --scale); a baseline acts with its deterministic actor.
//
//   rsd act --run runs/pm --obs "0.8,0.8,0.1,0.1" --risk cvar:0.1
//   {"algo":"rs-diffuser","seed":0,"risk":"cvar:0.1","action":[-0.1,-0.04]}
#include <torch/torch.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "rsd/agents/offline/offline_trainer.h"
#include "rsd/agents/rs_diffuser/options.h"
#include "rsd/agents/rs_diffuser/rs_diffuser.h"
#include "rsd/agents/rs_diffuser/trainer.h"
#include "rsd/cli/commands.h"
#include "rsd/cli/run_dir.h"
#include "rsd/core/config.h"
#include "rsd/core/error.h"
#include "rsd/core/text.h"
#include "rsd/nn/runtime.h"

namespace fs = std::filesystem;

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
  const fs::path run(args.run);
  core::Config config = fs::exists(run / "config.toml") ? core::Config::FromFile(run / "config.toml") : core::Config();
  const std::string algo = config.GetString("train.algo", "rs-diffuser");
  const int64_t seed = args.seed >= 0 ? args.seed : TrainedSeeds(run).front();
  const fs::path checkpoint = agents::LatestCheckpoint(SeedDir(run, seed));
  const std::vector<double> values = core::ParseNumbers(args.obs, "--obs");
  at::Tensor obs = torch::tensor(values, torch::kFloat64).to(torch::kFloat32).unsqueeze(0);
  nlohmann::json out = {{"algo", algo}, {"seed", seed}};
  at::Tensor action;
  if (algo == "rs-diffuser") {
    agents::RsDiffuser model = agents::RsDiffuser::LoadWeights(checkpoint);
    RSD_CHECK(static_cast<int64_t>(values.size()) == model.shape().obs_dim,
              "--obs has {} values; this run's observations have {}", values.size(), model.shape().obs_dim);
    agents::PlanOptions plan = agents::ReadRsDiffuserOptions(config).plan;
    if (!args.risk.empty()) plan.risk = args.risk;
    if (args.scale_given) plan.sampler.guide_scale = args.scale;
    if (plan.risk == "none") plan.sampler.guide_scale = 0.0;
    model.SetPlanOptions(plan);
    model.SetInferenceSeed(args.inference_seed);
    action = model.Act(obs);
    out["risk"] = plan.risk;
    out["scale"] = plan.sampler.guide_scale;
  } else {
    RSD_CHECK(!args.scale_given, "--scale is RS-Diffuser's guidance scale; {} has none", algo);
    std::unique_ptr<agents::offline::OfflineAgent> agent = agents::offline::LoadOfflineAgent(checkpoint, config);
    RSD_CHECK(static_cast<int64_t>(values.size()) == agent->spec().obs_dim,
              "--obs has {} values; this run's observations have {}", values.size(), agent->spec().obs_dim);
    RSD_CHECK(args.risk.empty() || agent->risk_conditioned() || args.risk == agent->risk(),
              "{} was trained for risk '{}' (fixed at training time); --risk {} cannot change it", algo, agent->risk(),
              args.risk);
    if (!args.risk.empty()) agent->SetRisk(args.risk);  // risk-conditioned agents (OWCPG) act for any level
    action = agent->Act(obs);
    out["risk"] = agent->risk();
  }
  const at::Tensor a = action.to(torch::kFloat64).contiguous();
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
