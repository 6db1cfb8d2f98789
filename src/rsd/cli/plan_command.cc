// `rsd plan`: samples plans for one state and shows what the planner intends and how the risk dial
// moves it: every plan with the critic's predicted quantiles and ρ, as CSV. `--score FILE` instead
// reads plans in that CSV layout (plan, frame, s0 … s{D−1}; other columns ignored) — windows cut
// from a dataset, hand-drawn detours — and gives each the critic's quantiles and ρ, so the
// critic's view of any path can be set against what is known about it.
//
// Feasibility (issue #20): each plan's frame-to-frame changes, in the model's normalised state
// units, and with `--data` the largest change between two consecutive rows of any episode of that
// data, so a plan that moves further in one step than the data ever does — a plan off the
// dynamics the planner learnt, where the critic has never been trained — shows as such.
// `--summary F` writes these figures and ρ's as JSON.
#include <torch/torch.h>

#include <algorithm>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "rsd/agents/rs_diffuser/options.h"
#include "rsd/agents/rs_diffuser/rs_diffuser.h"
#include "rsd/core/config.h"
#include "rsd/agents/rs_diffuser/trainer.h"
#include "rsd/cli/commands.h"
#include "rsd/agents/run_dir.h"
#include "rsd/core/atomic_file.h"
#include "rsd/core/csv_tables.h"
#include "rsd/core/error.h"
#include "rsd/core/text.h"
#include "rsd/data/dataset_io.h"
#include "rsd/nn/runtime.h"
#include "rsd/risk/return_metrics.h"
#include "rsd/risk/risk_measure.h"

namespace fs = std::filesystem;

namespace rsd::cli {
namespace {

struct PlanArgs {
  std::string run;
  int64_t seed = -1;
  std::string state;
  std::string risk = "cvar:0.1";
  double scale = 0;
  int count = 64;
  int steps = 20;
  std::string sampler = "ddim";
  std::string guide_norm;  // empty: the run's plan.guide_norm
  bool scale_given = false, steps_given = false, sampler_given = false, noise_time_given = false;
  std::string out;
  std::string score;
  uint64_t sample_seed = 0;
  double noise_time = 0;  // with --score and noise_time_given: noise the plans to this diffusion time first
  std::string data;     // a dataset whose largest one-step change the plans' steps are set against
  std::string summary;  // write the figures as JSON here
};

// Each plan's frame-to-frame changes ‖x_{f+1} − x_f‖ in normalised units: [P, frames − 1].
at::Tensor PlanSteps(const at::Tensor& normalized_plans) {
  const int64_t frames = normalized_plans.size(1);
  return (normalized_plans.narrow(1, 1, frames - 1) - normalized_plans.narrow(1, 0, frames - 1))
      .pow(2).sum(-1).sqrt();
}

// The largest ‖s_{i+1} − s_i‖ (normalised) between consecutive rows of one episode of `dataset`.
double DataLargestStep(const data::OfflineDataset& dataset, const data::Normalizer& normalizer) {
  RSD_CHECK(dataset.obs_dim == normalizer.dim(), "--data has observations of width {} but the model's have {}",
            dataset.obs_dim, normalizer.dim());
  double largest = 0;
  for (const data::Episode& e : dataset.Episodes()) {
    if (e.length() < 2) continue;
    const at::Tensor obs = torch::from_blob(const_cast<float*>(dataset.Observation(e.begin)),
                                            {1, e.length(), dataset.obs_dim}, torch::kFloat32);
    largest = std::max(largest, PlanSteps(normalizer.Normalize(obs)).max().item<double>());
  }
  return largest;
}

std::vector<float> ParseState(const std::string& text, int expected) {
  const std::vector<double> values = core::ParseNumbers(text, "--state");
  RSD_CHECK(static_cast<int>(values.size()) == expected,
            "--state has {} values but the model's observations have {}", values.size(), expected);
  return std::vector<float>(values.begin(), values.end());
}

// Plans [P, frames, dim] (raw units) from a CSV with columns plan, frame, s0 … s{dim−1}.
at::Tensor ReadPlansCsv(const std::string& path, int64_t frames, int64_t dim) {
  core::PlanTable table = core::ParsePlanCsv(core::ReadFile(path), frames, dim, path);
  return torch::from_blob(table.values.data(), {table.plans, frames, dim}, torch::kFloat32).clone();
}

void RunPlan(const PlanArgs& args) {
  nn::ConfigureRuntime(1);
  const fs::path run(args.run);
  fs::path seed_dir = run;
  if (!fs::exists(run / "checkpoints")) {
    seed_dir = agents::SeedDir(run, args.seed >= 0 ? args.seed : agents::TrainedSeeds(run).front());
  }
  agents::RsDiffuser model = agents::RsDiffuser::LoadWeights(agents::LatestCheckpoint(seed_dir));
  RSD_CHECK(!args.score.empty() || !args.state.empty(), "rsd plan needs --state (sample plans) or --score FILE");

  // The run's preset supplies the plan settings; flags given on the command line replace them.
  agents::PlanOptions options;
  if (fs::exists(run / "config.toml")) {
    core::Config config = core::Config::FromFile(run / "config.toml");
    options = agents::ReadRsDiffuserOptions(config).plan;
  }
  options.risk = args.risk;
  options.candidates = 1;  // show every sampled plan, not only the best
  if (args.sampler_given) options.sampler.kind = args.sampler;
  if (args.steps_given) options.sampler.steps = args.steps;
  if (args.scale_given) options.sampler.guide_scale = args.scale;
  if (!args.guide_norm.empty()) options.sampler.guide_norm = args.guide_norm;
  model.SetPlanOptions(options);
  model.SetInferenceSeed(args.sample_seed);
  agents::PlanResult result;
  if (args.score.empty()) {
    const std::vector<float> state = ParseState(args.state, model.shape().obs_dim);
    const at::Tensor obs = torch::tensor(state).unsqueeze(0).repeat({args.count, 1});
    result = model.Plan(obs);
  } else {
    RSD_CHECK(args.risk != "none", "--score ranks plans by a risk measure; give --risk (e.g. cvar:0.1)");
    result.plans = ReadPlansCsv(args.score, model.frames(), model.shape().obs_dim);
    const at::Tensor normalized = model.shape().normalizer.Normalize(result.plans);
    const at::Tensor unit = args.noise_time_given ? model.NoisedCriticQuantiles(normalized, args.noise_time)
                                                 : model.CriticQuantiles(normalized);
    result.quantiles = model.shape().return_scale.FromUnit(unit);
    result.rho = risk::ParseRisk(args.risk).Apply(result.quantiles);
  }
  const int64_t count = result.plans.size(0);

  // One row per (plan, frame): the planned state, then the plan's ρ and quantiles.
  const int64_t frames = result.plans.size(1), dim = result.plans.size(2);
  const int64_t n = result.quantiles.size(1);
  std::string csv = "plan,frame";
  for (int64_t d = 0; d < dim; ++d) csv += fmt::format(",s{}", d);
  csv += ",rho";
  for (int64_t q = 0; q < n; ++q) csv += fmt::format(",q{}", q);
  csv += "\n";
  const at::Tensor plans = result.plans.contiguous();
  for (int64_t p = 0; p < count; ++p) {
    std::string tail = fmt::format(",{:.6g}", result.rho[p].item<double>());
    for (int64_t q = 0; q < n; ++q) tail += fmt::format(",{:.6g}", result.quantiles[p][q].item<double>());
    for (int64_t f = 0; f < frames; ++f) {
      csv += fmt::format("{},{}", p, f);
      for (int64_t d = 0; d < dim; ++d) csv += fmt::format(",{:.6g}", plans[p][f][d].item<double>());
      csv += tail + "\n";
    }
  }
  if (!args.out.empty()) {
    core::WriteFileAtomic(args.out, csv);
  }
  std::vector<double> rho(count);
  for (int p = 0; p < count; ++p) rho[p] = result.rho[p].item<double>();
  const risk::ReturnStats s = risk::SummarizeReturns(rho, 0.1);
  std::cout << fmt::format("{} plans {} {} under {}{}: rho mean {:.3f}, min {:.3f}, max {:.3f}\n", count,
                           args.score.empty() ? "from" : "scored by", seed_dir.string(), args.risk,
                           args.score.empty() ? fmt::format(" (scale {})", options.sampler.guide_scale) : "",
                           s.mean, s.min, s.max);
  const at::Tensor final_mean = result.plans.select(1, frames - 1).mean(0).contiguous();  // [D]
  const float* m = final_mean.data_ptr<float>();
  std::cout << fmt::format("\nfinal planned state, mean over plans: [{}]\n",
                           fmt::join(std::vector<float>(m, m + dim), ", "));
  // How far each plan moves per step, against the data's largest step.
  const at::Tensor steps = PlanSteps(model.shape().normalizer.Normalize(result.plans));  // [P, frames − 1]
  const at::Tensor largest = std::get<0>(steps.max(1));                                  // [P]
  nlohmann::json summary = {{"run", seed_dir.string()},
                            {"risk", args.risk},
                            {"plans", count},
                            {"rho", {{"mean", s.mean}, {"min", s.min}, {"max", s.max}}},
                            // The critic's view of the same plans whatever ρ guided them, mean over plans.
                            {"predicted_cvar_0.1", risk::ParseRisk("cvar:0.1").Apply(result.quantiles).mean().item<double>()},
                            {"predicted_mean", result.quantiles.mean().item<double>()},
                            {"step_median", steps.median().item<double>()},
                            {"largest_step_per_plan_median", largest.median().item<double>()},
                            {"largest_step", largest.max().item<double>()}};
  if (args.score.empty()) {
    summary["state"] = args.state;
    summary["scale"] = args.risk == "none" ? 0.0 : options.sampler.guide_scale;  // "none" plans unguided
    summary["sampler"] = {{"kind", options.sampler.kind}, {"steps", options.sampler.steps}};
    summary["guide_norm"] = options.sampler.guide_norm;
    // How steep the risk measure's gradient was where it guided (before any normalisation).
    // One Plan call: the raw gradient's mean RMS over the plans at each sampling step, and overall.
    const std::vector<double>& by_step = model.counts().guide_rms_by_step;
    if (!by_step.empty()) {
      summary["guide_rms_by_step"] = by_step;
      double sum = 0.0;
      for (double r : by_step) sum += r;
      summary["guide_rms_mean"] = sum / static_cast<double>(by_step.size());
    }
    summary["sample_seed"] = args.sample_seed;
  } else {
    summary["scored"] = args.score;
  }
  std::cout << fmt::format("steps between frames (normalised units): median {:.3f}; each plan's largest: median {:.3f}, "
                           "max {:.3f}\n",
                           summary["step_median"].get<double>(), summary["largest_step_per_plan_median"].get<double>(),
                           summary["largest_step"].get<double>());
  if (!args.data.empty()) {
    const double data_largest = DataLargestStep(data::LoadDataset(args.data), model.shape().normalizer);
    const double beyond = (steps > data_largest).to(torch::kFloat64).mean().item<double>();
    const double plans_beyond = (largest > data_largest).to(torch::kFloat64).mean().item<double>();
    summary["data"] = args.data;
    summary["data_largest_step"] = data_largest;
    summary["steps_beyond_data"] = beyond;
    summary["plans_beyond_data"] = plans_beyond;
    std::cout << fmt::format("the data's largest step {:.3f}: {:.1f} % of planned steps and {:.1f} % of plans go beyond it\n",
                             data_largest, 100 * beyond, 100 * plans_beyond);
  }
  if (!args.out.empty()) std::cout << "plans written to " << args.out << "\n";
  if (!args.summary.empty()) {
    core::WriteFileAtomic(args.summary, summary.dump(2) + "\n");
    std::cout << "summary written to " << args.summary << "\n";
  }
}

}  // namespace

void RegisterPlanCommand(CLI::App& app, CommandRegistry& commands) {
  auto args = std::make_shared<PlanArgs>();
  CLI::App* cmd = app.add_subcommand("plan", "Sample plans for one state (or score given ones) with the critic's quantiles and rho");
  cmd->add_option("--run", args->run, "run directory (runs/NAME) or one seed's directory")->required();
  cmd->add_option("--seed", args->seed, "which trained seed (default: the lowest)");
  cmd->add_option("--state", args->state, "the current state, comma separated (sampling)");
  cmd->add_option("--score", args->score, "score the plans in this CSV (plan,frame,s0,…) instead of sampling");
  cmd->add_option("--risk", args->risk, "cvar:A, upper:A, var:A, mean, wang:ETA or none")->default_val("cvar:0.1");
  cmd->add_option("--scale", args->scale, "guidance scale w (default: the run's plan.scale)");
  cmd->add_option("--guide-norm", args->guide_norm,
                  "guidance step: none (the paper's gradient) or rms (each plan's gradient over its RMS; "
                  "default: the run's plan.guide_norm)");
  cmd->add_option("-n", args->count, "number of plans")->default_val(64)->check(AtLeastOne());
  cmd->add_option("--steps", args->steps, "sampling steps (default: the run's plan.steps)")->check(AtLeastOne());
  cmd->add_option("--sampler", args->sampler, "ddim or ddpm (default: the run's plan.sampler)");
  cmd->add_option("--sample-seed", args->sample_seed, "seed of the sampling noise")->default_val(0);
  cmd->add_option("--out", args->out, "write every plan to this CSV");
  cmd->add_option("--data", args->data,
                  "set the plans' frame-to-frame steps against the largest one-step change of this dataset's episodes");
  cmd->add_option("--summary", args->summary, "write rho's and the steps' figures to this JSON file");
  cmd->add_option("--noise-time", args->noise_time,
                  "with --score: noise each plan to this diffusion time in [t_min, 1] (seeded by --sample-seed) and "
                  "score it with the guiding critic at that time, as guidance reads it");
  commands.Add(cmd, [args, cmd] {
    args->scale_given = cmd->count("--scale") > 0;
    args->steps_given = cmd->count("--steps") > 0;
    args->sampler_given = cmd->count("--sampler") > 0;
    args->noise_time_given = cmd->count("--noise-time") > 0;
    RSD_CHECK(!args->noise_time_given || !args->score.empty(), "--noise-time goes with --score FILE");
    RunPlan(*args);
  });
}

}  // namespace rsd::cli
