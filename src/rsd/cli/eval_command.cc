// `rsd eval`: evaluates every trained seed of a run under one or more risk settings, prints the
// paper's table row (and the Table 3-style sweep for a list), writes eval/<risk>.json, per-episode
// CSVs and pictures, and rebuilds report.md.
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>

#include "rsd/agents/baselines/registry.h"
#include "rsd/agents/offline/offline_trainer.h"
#include "rsd/agents/rs_diffuser/options.h"
#include "rsd/agents/rs_diffuser/rs_diffuser.h"
#include "rsd/agents/rs_diffuser/trainer.h"
#include "rsd/cli/commands.h"
#include "rsd/agents/run_dir.h"
#include "rsd/core/error.h"
#include "rsd/core/atomic_file.h"
#include "rsd/core/config.h"
#include "rsd/core/rng.h"
#include "rsd/core/text.h"
#include "rsd/core/thread_pool.h"
#include "rsd/envs/point_mass.h"
#include "rsd/eval/calibration.h"
#include "rsd/eval/metrics.h"
#include "rsd/eval/plots.h"
#include "rsd/eval/report.h"
#include "rsd/eval/rollout.h"
#include "rsd/nn/packed_linear.h"
#include "rsd/nn/runtime.h"
#include "rsd/risk/return_metrics.h"

namespace fs = std::filesystem;

namespace rsd::cli {
namespace {

struct EvalArgs {
  std::string run;
  std::string env;
  std::string risks = "cvar:0.1";
  double scale = 0;
  bool scale_given = false;
  bool risk_given = false;
  int episodes = 100;
  uint64_t eval_seed = 1000;
  int candidates = 0;  // 0: the preset's
  int execute = 0;     // 0: the preset's
  int steps = 0;       // 0: the preset's
  bool no_reference = false;
  std::vector<std::string> sets;
  std::string model_xml;
  int threads = 0;  // intra-op threads; 0: the cores the side-by-side jobs leave over
  std::string kernels;  // "" : the preset's plan.fused; fused | libtorch
  std::string products;  // "" : the preset's plan.products; fp32 | bf16
  std::string guide_norm;  // "" : the preset's plan.guide_norm; none | rms
  std::string rank_with;  // another run whose seed-S critic ranks seed S's candidates
  int64_t checkpoint = 0;  // 0: each seed's latest checkpoint; else the one saved at that step
  int jobs = 0;  // (risk, seed) evaluations side by side; 0: as many as the cores hold at --threads each
  bool calibration = false;  // also write eval/calibration/<risk>.json (RS-Diffuser's critic, issue #20)
  std::string out;  // "" : the folder EvalDir picks; else this evaluation's files go here
};

// Where one evaluation's files go: eval/ for the latest checkpoints (the run's result), a folder
// per step for an earlier one, so a learning curve never overwrites the final figures; --out for a
// diagnostic evaluation (another guidance scale) that must not replace the run's own figures.
fs::path EvalDir(const fs::path& run, const EvalArgs& args) {
  if (!args.out.empty()) return args.out;
  return args.checkpoint == 0 ? run / "eval" : run / "eval" / fmt::format("step_{:08d}", args.checkpoint);
}

// Each seed's checkpoint to evaluate (--checkpoint, else the latest) and the training step it holds.
struct SeedCheckpoints {
  std::vector<fs::path> dirs;
  std::vector<int64_t> steps;
};
// Without --checkpoint every seed must have reached the run's train.steps: the protocol reports
// final checkpoints, and a seed still training (or stopped) would silently enter the table with a
// shorter budget than the others.
SeedCheckpoints CheckpointsToEvaluate(const fs::path& run, const std::vector<int64_t>& seeds, const EvalArgs& args,
                                      int64_t train_steps) {
  SeedCheckpoints c;
  for (int64_t seed : seeds) {
    c.dirs.push_back(agents::SeedCheckpoint(run, seed, args.checkpoint));
    c.steps.push_back(agents::CheckpointStep(c.dirs.back()));
    RSD_CHECK(args.checkpoint != 0 || c.steps.back() >= train_steps,
              "{}: seed {} is trained to step {} of the run's {} (train.steps in {}): it is still training or was "
              "stopped. Finish it with `rsd train … --out {} --seeds {} --resume`, or evaluate an earlier checkpoint "
              "of every seed with --checkpoint STEP",
              run.string(), seed, c.steps.back(), train_steps, (run / "config.toml").string(), run.string(), seed);
  }
  return c;
}

void WriteEpisodesCsv(const fs::path& path, const std::vector<int64_t>& seeds,
                      const std::vector<eval::EvalRun>& runs) {
  std::string csv = "seed,episode,return,length,violations,penalties,terminated,reached_goal\n";
  for (size_t s = 0; s < runs.size(); ++s) {
    for (size_t i = 0; i < runs[s].episodes.size(); ++i) {
      const eval::EpisodeRecord& e = runs[s].episodes[i];
      csv += fmt::format("{},{},{:.6g},{},{},{},{},{}\n", seeds[s], i, e.episode_return, e.length,
                         e.violations, e.penalties, int(e.terminated), int(e.reached_goal));
    }
  }
  core::WriteFileAtomic(path, csv);
}

// eval/<risk>.json, the per-episode CSV and the pictures of one risk setting, for any algorithm.
void WriteEvalOutputs(const fs::path& run, const EvalArgs& args, core::Config& env_config, const std::string& risk_spec,
                      const std::vector<int64_t>& seeds, const std::vector<eval::EvalRun>& runs,
                      const nlohmann::json& out) {
  const std::string stem = eval::RiskFileStem(risk_spec);
  const fs::path dir = EvalDir(run, args);
  core::WriteFileAtomic(dir / (stem + ".json"), out.dump(2) + "\n");
  WriteEpisodesCsv(dir / (stem + "_episodes.csv"), seeds, runs);
  if (args.env == "risky-pointmass") {
    envs::PointMassOptions pm = envs::ReadPointMassOptions(env_config);
    eval::PlotPaths(dir / (stem + "_paths.png"), runs.front().episodes,
                    eval::ArenaDrawing{pm.disk_x, pm.disk_y, pm.disk_radius, pm.goal_x, pm.goal_y},
                    fmt::format("{} (seed {}), {} episodes", risk_spec, seeds.front(), args.episodes));
  }
  std::vector<double> returns;
  for (const auto& r : runs) {
    for (const auto& e : r.episodes) returns.push_back(e.episode_return);
  }
  eval::PlotReturnHistogram(dir / (stem + "_returns.png"), returns,
                            fmt::format("episode returns under {} (all seeds)", risk_spec));
}

std::string TableHeader(size_t seeds, int episodes) {
  return fmt::format("{:<12} {:>6} {:>16} {:>16} {:>16} {:>14}  ({} seeds × {} episodes)\n", "risk", "scale", "mean",
                     "median", "CVaR_0.1", "violations", seeds, episodes);
}

std::string TableRow(const std::string& risk_spec, double scale, const eval::SeedAggregate& agg) {
  const auto cell = [](const eval::MetricSpread& m) { return fmt::format("{:.2f} ± {:.2f}", m.mean, m.std); };
  return fmt::format("{:<12} {:>6} {:>16} {:>16} {:>16} {:>14}\n", risk_spec, scale, cell(agg.mean), cell(agg.median),
                     cell(agg.cvar), cell(agg.violations));
}

std::vector<std::string> RecordedEnvSettings(const fs::path& run, const std::string& env) {
  if (!fs::exists(run / "dataset.json")) return {};
  const nlohmann::json d = nlohmann::json::parse(core::ReadFile(run / "dataset.json"));
  const nlohmann::json& meta = d.value("metadata", nlohmann::json::object());
  if (meta.value("env", "") != env || !meta.contains("env_config")) return {};
  const std::vector<std::string> settings =
      core::Config::FromString(meta.at("env_config").get<std::string>(), "dataset env_config").Assignments("env");
  if (!settings.empty()) spdlog::info("environment settings from the training data: {}", fmt::join(settings, " "));
  return settings;
}

// The environment as the training data saw it (the dataset's recorded env.* settings, e.g. the
// cheetah's expert penalty threshold), then the user's --set on top.
core::Config EvalEnvConfig(const fs::path& run, const EvalArgs& args) {
  core::Config env_config;
  env_config.Override(RecordedEnvSettings(run, args.env));
  env_config.Override(args.sets);
  if (!args.model_xml.empty()) env_config.Override("env.model_xml=" + args.model_xml);
  envs::MakeEnv(args.env, env_config);
  env_config.CheckAllUsed();
  return env_config;
}

// The environment must have the observation and action widths the run was trained on; checked
// before anything is written into the run.
void CheckEnvMatchesRun(const EvalArgs& args, core::Config env_config, int obs_dim, int act_dim) {
  const std::unique_ptr<envs::Env> env = envs::MakeEnv(args.env, env_config);
  const envs::EnvSpec& spec = env->spec();
  RSD_CHECK(spec.obs_dim == obs_dim && spec.act_dim == act_dim,
            "--env {} has observations of width {} and actions of width {}, but {} was trained on {} and {}; "
            "evaluate it on the environment its data came from (see {}/dataset.json)",
            args.env, spec.obs_dim, spec.act_dim, args.run, obs_dim, act_dim, args.run);
}

// Runs jobs 0 … n−1 on `threads` threads. Each job borrows one of `sets` (one per thread: a set is
// every seed's model, so no model is used by two threads at once) for its whole length.
template <class Set>
void RunJobsSideBySide(size_t n, int threads, std::vector<Set>& sets, const std::function<void(size_t, Set&)>& job) {
  std::vector<size_t> free_sets(sets.size());
  for (size_t i = 0; i < free_sets.size(); ++i) free_sets[i] = i;
  std::mutex free_mutex;
  core::ThreadPool pool(threads);
  pool.ParallelFor(static_cast<int>(n), [&](int j) {
    size_t set = 0;
    {
      std::lock_guard<std::mutex> lock(free_mutex);
      set = free_sets.back();
      free_sets.pop_back();
    }
    job(static_cast<size_t>(j), sets[set]);
    std::lock_guard<std::mutex> lock(free_mutex);
    free_sets.push_back(set);
  });
}

// How many (risk, seed) evaluations run at a time. With --threads left out, the cores those jobs
// leave over become intra-op threads: one evaluation on 2 cores plans on both (100 PointMass
// episodes of the preset, session 21: 41 s on 1 thread, 24.5 s on 2), two run side by side on
// one thread each (two seeds: 42.7 s, against 49.0 s one after the other on 2 threads). The
// episodes are the same bits at any thread count.
int EvalJobs(const EvalArgs& args, size_t n_jobs) {
  const int jobs = std::max(
      1, std::min<int>(static_cast<int>(n_jobs), args.jobs > 0 ? args.jobs : DefaultJobs(std::max(1, args.threads))));
  if (args.threads == 0) nn::ConfigureRuntime(std::max(1, DefaultJobs(1) / jobs));
  return jobs;
}

// eval/calibration/<risk>.json (beside, not among, the evaluations): each seed's critic calibration and, over seeds, mean ± std of the
// figures a reader compares (predicted against realised CVaR_0.1 and mean, coverage error, rank
// correlations).
void WriteCalibration(const fs::path& path, const std::string& risk_spec, const EvalArgs& args,
                      const std::vector<int64_t>& seeds, const std::vector<eval::Calibration>& calibrations) {
  nlohmann::json per_seed = nlohmann::json::array();
  std::map<std::string, std::vector<double>> figures;
  for (size_t s = 0; s < seeds.size(); ++s) {
    const eval::Calibration& c = calibrations[s];
    nlohmann::json j = eval::ToJson(c);
    j["seed"] = seeds[s];
    per_seed.push_back(j);
    figures["coverage_error"].push_back(c.coverage_error);
    figures["first_decision_predicted_cvar"].push_back(c.first_decision.predicted_cvar);
    figures["first_decision_realised_cvar"].push_back(c.first_decision.realised_cvar);
    figures["first_decision_predicted_mean"].push_back(c.first_decision.predicted_mean);
    figures["first_decision_realised_mean"].push_back(c.first_decision.realised_mean);
    figures["all_decisions_predicted_cvar"].push_back(c.all_decisions.predicted_cvar);
    figures["all_decisions_realised_cvar"].push_back(c.all_decisions.realised_cvar);
    figures["rank_correlation_mean"].push_back(c.rank_correlation_mean);
    figures["rank_correlation_cvar"].push_back(c.rank_correlation_cvar);
  }
  nlohmann::json aggregate = nlohmann::json::object();
  for (const auto& [name, values] : figures) {
    aggregate[name] = {{"mean", risk::Mean(values)}, {"std", risk::StdDev(values)}};
  }
  const nlohmann::json out = {{"env", args.env},   {"risk", risk_spec},          {"episodes", args.episodes},
                              {"eval_seed", args.eval_seed}, {"per_seed", per_seed}, {"aggregate", aggregate}};
  core::CreateDirectories(path.parent_path());
  core::WriteFileAtomic(path, out.dump(2) + "\n");
}

// A baseline (CQL, CODAC, …): its risk is fixed at training, so one evaluation per run, labelled
// with that risk; the same episodes, metrics and files as RS-Diffuser's.
void RunBaselineEval(const EvalArgs& args, const std::string& algo, core::Config& run_config) {
  const fs::path run(args.run);
  const std::vector<int64_t> seeds = agents::TrainedSeeds(run);
  core::Config env_config = EvalEnvConfig(run, args);
  RSD_CHECK(!args.scale_given && args.candidates == 0 && args.steps == 0 && args.execute == 0 && args.kernels.empty() &&
                args.rank_with.empty() && args.guide_norm.empty(),
            "--scale, --guide-norm, --candidates, --steps, --execute, --kernels and --rank-with are RS-Diffuser's "
            "planning settings; "
            "{} has none", algo);
  RSD_CHECK(!args.calibration,
            "--calibration compares RS-Diffuser's critic quantiles with the returns that followed; {} has no return "
            "distribution per plan to check: drop --calibration", algo);
  using AgentSet = std::vector<std::unique_ptr<agents::offline::OfflineAgent>>;
  const SeedCheckpoints checkpoints = CheckpointsToEvaluate(run, seeds, args, run_config.GetInt("train.steps", 0));
  const auto load_agents = [&] {
    AgentSet set;
    for (const fs::path& dir : checkpoints.dirs) set.push_back(agents::offline::LoadOfflineAgent(dir, run_config));
    return set;
  };
  std::vector<AgentSet> agent_sets;
  agent_sets.push_back(load_agents());
  AgentSet& agents = agent_sets.front();
  // A risk-conditioned agent (OWCPG) acts for every level asked; the others for their own only.
  std::vector<std::string> risks = {agents.front()->risk()};
  if (args.risk_given) risks = core::SplitList(args.risks);
  for (const std::string& spec : risks) {
    RSD_CHECK(agents.front()->risk_conditioned() || spec == agents.front()->risk(),
              "{} was trained for risk '{}' (fixed at training time); --risk {} cannot change it. Omit --risk, or train "
              "another run with that risk", algo, agents.front()->risk(), spec);
    for (auto& agent : agents) agent->SetRisk(spec);  // checks every spec before any work
  }
  CheckEnvMatchesRun(args, env_config, agents.front()->spec().obs_dim, agents.front()->spec().act_dim);
  core::CreateDirectories(EvalDir(run, args));
  eval::RecordCommand(run, CommandLine());
  // The (risk, seed) evaluations side by side, as RS-Diffuser's below. Every set is freshly loaded,
  // so an agent that samples (Diffusion-QL, UDAC) starts each seed's only evaluation from the same
  // generator state as one after the other; a risk-conditioned agent (OWCPG) acts
  // deterministically, so its order of risks does not matter.
  const size_t n_jobs = risks.size() * seeds.size();
  const int jobs = EvalJobs(args, n_jobs);
  while (static_cast<int>(agent_sets.size()) < jobs) agent_sets.push_back(load_agents());
  std::vector<eval::EvalRun> all_runs(n_jobs);
  std::vector<eval::EpisodeMetrics> all_metrics(n_jobs);
  if (jobs > 1) spdlog::info("{} evaluations (risks × seeds), {} at a time", n_jobs, jobs);
  RunJobsSideBySide<AgentSet>(n_jobs, jobs, agent_sets, [&](size_t j, AgentSet& set) {
    const size_t r = j / seeds.size(), s = j % seeds.size();
    set[s]->SetRisk(risks[r]);
    core::Config job_env_config = env_config;
    all_runs[j] = eval::RunEpisodes(args.env, job_env_config, *set[s], args.episodes, args.eval_seed);
    const eval::EpisodeMetrics& m = all_metrics[j] = eval::ComputeMetrics(all_runs[j].episodes);
    spdlog::info("{} {} seed {}: mean {:.2f}  CVaR_0.1 {:.2f}  violations {:.2f}  ({:.1f}s)", algo, risks[r], seeds[s],
                 m.mean, m.cvar, m.violations, all_runs[j].seconds);
  });

  std::string table = TableHeader(seeds.size(), args.episodes);
  for (size_t r = 0; r < risks.size(); ++r) {
    const std::string& risk_spec = risks[r];
    std::vector<eval::EvalRun> runs;
    std::vector<eval::EpisodeMetrics> metrics;
    nlohmann::json per_seed = nlohmann::json::array();
    double ms_per_decision = 0;
    for (size_t s = 0; s < seeds.size(); ++s) {
      runs.push_back(std::move(all_runs[r * seeds.size() + s]));
      metrics.push_back(all_metrics[r * seeds.size() + s]);
      ms_per_decision += runs.back().ms_per_decision / static_cast<double>(seeds.size());
      nlohmann::json j = eval::ToJson(metrics.back());
      j["seed"] = seeds[s];
      j["seconds"] = runs.back().seconds;
      per_seed.push_back(j);
    }
    const eval::SeedAggregate agg = eval::Aggregate(metrics);
    const nlohmann::json out = {{"env", args.env},
                                {"algo", algo},
                                {"risk", risk_spec},
                                {"scale", 0.0},
                                {"episodes", args.episodes},
                                {"eval_seed", args.eval_seed},
                                {"blas_kernel", nn::BlasKernelName()},
                                {"inference_kernels", "libtorch"},
                                {"per_seed", per_seed},
                                {"aggregate", eval::ToJson(agg)},
                                {"cost", {{"ms_per_decision", ms_per_decision}}},
                                // The algorithm's settings, CPU-speed variants included (e.g. codac.critic = qr).
                                {"options", run_config.Assignments(agents::baselines::BaselineSection(algo))},
                                {"train_steps", run_config.GetInt("train.steps", 0)},
                                {"checkpoint_steps", checkpoints.steps}};
    WriteEvalOutputs(run, args, env_config, risk_spec, seeds, runs, out);
    table += TableRow(risk_spec, 0.0, agg);
  }
  std::cout << table;
  if (!eval::GnuplotAvailable()) std::cout << "(no pictures: gnuplot is not installed)\n";
  std::cout << "report: " << eval::WriteRunReport(run).string() << "\n";
}

void RunEval(const EvalArgs& args) {
  nn::ConfigureRuntime(std::max(1, args.threads));  // until EvalJobs knows how many jobs share the cores
  const fs::path run(args.run);
  core::Config run_config = fs::exists(run / "config.toml") ? core::Config::FromFile(run / "config.toml") : core::Config();
  const std::string algo = run_config.GetString("train.algo", "rs-diffuser");
  if (algo != "rs-diffuser") {
    RSD_CHECK(args.products.empty(), "--products chooses RS-Diffuser's fused planning products; this run is {}, "
              "whose networks evaluate in FP32: drop --products", algo);
    RunBaselineEval(args, algo, run_config);
    return;
  }
  const std::vector<int64_t> seeds = agents::TrainedSeeds(run);
  const agents::PlanOptions preset = agents::ReadRsDiffuserOptions(run_config).plan;
  core::Config env_config = EvalEnvConfig(run, args);

  std::vector<std::string> risks = core::SplitList(args.risks);
  for (const auto& r : risks) {
    if (r != "none") risk::ParseRisk(r);  // reject bad specs before any work
  }
  if (risks.size() > 1 && !args.no_reference && std::find(risks.begin(), risks.end(), "none") == risks.end()) {
    risks.push_back("none");  // unguided sampling, for reference
  }
  const SeedCheckpoints checkpoints = CheckpointsToEvaluate(run, seeds, args, run_config.GetInt("train.steps", 0));
  agents::ModelOptions ranking_options;
  // Every seed's model (with its ranking model for --rank-with). Each parallel job takes a whole
  // set, so no model is planned with by two threads at once.
  const auto load_models = [&] {
    std::vector<agents::RsDiffuser> set;
    for (const fs::path& dir : checkpoints.dirs) set.push_back(agents::RsDiffuser::LoadWeights(dir));
    ranking_options = set.front().options();
    if (!args.rank_with.empty()) {
      for (size_t s = 0; s < seeds.size(); ++s) {
        const fs::path dir = agents::SeedDir(args.rank_with, seeds[s]);
        RSD_CHECK(fs::exists(dir), "--rank-with {}: it has no seed_{} (this run's seeds must all be there)",
                  args.rank_with, seeds[s]);
        auto ranker =
            std::make_shared<agents::RsDiffuser>(agents::RsDiffuser::LoadWeights(agents::LatestCheckpoint(dir)));
        if (s == 0) ranking_options = ranker->options();
        set[s].SetRankingModel(std::move(ranker));
      }
    }
    return set;
  };
  std::vector<std::vector<agents::RsDiffuser>> model_sets;
  model_sets.push_back(load_models());

  // Which critic scores the candidates: a model's own ranking critic when it has one, else its guide.
  const std::string ranking_kind = ranking_options.ranking_critic == "clean"
                                       ? std::string("ranking critic (clean plans)")
                                       : fmt::format("guiding critic ({} plans)", ranking_options.critic_input);
  CheckEnvMatchesRun(args, env_config, model_sets.front().front().shape().obs_dim,
                     model_sets.front().front().shape().act_dim);

  // Each risk's plan settings (checked before anything is written into the run).
  std::vector<agents::PlanOptions> risk_options;
  for (const std::string& risk_spec : risks) {
    agents::PlanOptions options = preset;
    options.risk = risk_spec;
    if (args.scale_given) options.sampler.guide_scale = args.scale;
    if (args.candidates > 0) options.candidates = args.candidates;
    if (args.steps > 0) options.sampler.steps = args.steps;
    if (args.execute > 0) options.execute = args.execute;
    if (!args.kernels.empty()) options.fused = args.kernels == "fused";
    if (!args.products.empty()) options.products = args.products;
    if (!args.guide_norm.empty()) options.sampler.guide_norm = args.guide_norm;
    agents::CheckPlanProducts(options);
    diffusion::CheckSamplerOptions(options.sampler);
    nn::SetPlanningProducts(nn::ParseProducts(options.products));  // a CPU without BF16 fails here, not in a job
    // libtorch: the modules on torch's own products too (FastLinear falls back without the kernel).
    if (args.kernels == "libtorch") nn::SetPackedKernel(nn::PackedKernel::kBlas);
    if (risk_spec == "none") options.sampler.guide_scale = 0.0;
    risk_options.push_back(options);
  }
  core::CreateDirectories(EvalDir(run, args));
  eval::RecordCommand(run, CommandLine());

  // Every (risk, seed) evaluation is independent — its own model set, plan seed and copy of the
  // environment settings, the same start states and penalty streams (paired comparisons) — so
  // they run side by side on --jobs threads and give the same episodes as one after the other.
  const size_t n_jobs = risks.size() * seeds.size();
  const int jobs = EvalJobs(args, n_jobs);
  while (static_cast<int>(model_sets.size()) < jobs) model_sets.push_back(load_models());
  std::vector<eval::EvalRun> all_runs(n_jobs);
  std::vector<agents::PlanCounts> all_counts(n_jobs);
  std::vector<eval::EpisodeMetrics> all_metrics(n_jobs);
  std::vector<eval::Calibration> all_calibrations(n_jobs);
  if (jobs > 1) spdlog::info("{} evaluations (risks × seeds), {} at a time", n_jobs, jobs);
  RunJobsSideBySide<std::vector<agents::RsDiffuser>>(n_jobs, jobs, model_sets, [&](size_t j, std::vector<agents::RsDiffuser>& set) {
    const size_t r = j / seeds.size(), s = j % seeds.size();
    agents::RsDiffuser& model = set[s];
    model.SetPlanOptions(risk_options[r]);
    model.SetInferenceSeed(core::DeriveSeed(args.eval_seed, "plan", static_cast<uint64_t>(seeds[s])));
    const agents::PlanCounts before = model.counts();
    core::Config job_env_config = env_config;
    // With --calibration the model plans through a recorder that keeps each plan's quantiles.
    eval::PlanRecorder recorder(model);
    agents::Policy& policy = args.calibration ? static_cast<agents::Policy&>(recorder) : model;
    all_runs[j] = eval::RunEpisodes(args.env, job_env_config, policy, args.episodes, args.eval_seed);
    if (args.calibration) {
      all_calibrations[j] = eval::Calibrate(all_runs[j], recorder.quantiles(), model.options().gamma);
      const eval::Calibration& c = all_calibrations[j];
      spdlog::info("{} seed {}: critic calibration over {} decisions: coverage error {:.3f}; CVaR_0.1 predicted {:.2f} "
                   "realised {:.2f} (first decisions), rank correlation {:.2f}",
                   risks[r], seeds[s], c.all_decisions.decisions, c.coverage_error, c.first_decision.predicted_cvar,
                   c.first_decision.realised_cvar, c.rank_correlation_cvar);
    }
    const agents::PlanCounts& after = model.counts();
    all_counts[j].denoiser_calls = after.denoiser_calls - before.denoiser_calls;
    all_counts[j].guide_calls = after.guide_calls - before.guide_calls;
    all_counts[j].decisions = after.decisions - before.decisions;
    const eval::EpisodeMetrics& m = all_metrics[j] = eval::ComputeMetrics(all_runs[j].episodes);
    spdlog::info("{} seed {}: mean {:.2f}  CVaR_0.1 {:.2f}  violations {:.2f}  ({:.1f}s)", risks[r], seeds[s], m.mean,
                 m.cvar, m.violations, all_runs[j].seconds);
  });

  std::string table = TableHeader(seeds.size(), args.episodes);
  for (size_t r = 0; r < risks.size(); ++r) {
    const std::string& risk_spec = risks[r];
    const agents::PlanOptions& options = risk_options[r];
    std::vector<eval::EvalRun> runs;
    std::vector<eval::EpisodeMetrics> metrics;
    nlohmann::json per_seed = nlohmann::json::array();
    int64_t denoiser_calls = 0, guide_calls = 0, decisions = 0;
    double ms_per_decision = 0;
    for (size_t s = 0; s < seeds.size(); ++s) {
      const size_t job = r * seeds.size() + s;
      runs.push_back(std::move(all_runs[job]));
      metrics.push_back(all_metrics[job]);
      denoiser_calls += all_counts[job].denoiser_calls;
      guide_calls += all_counts[job].guide_calls;
      decisions += all_counts[job].decisions;
      ms_per_decision += runs.back().ms_per_decision / static_cast<double>(seeds.size());
      nlohmann::json j = eval::ToJson(metrics.back());
      j["seed"] = seeds[s];
      j["seconds"] = runs.back().seconds;
      per_seed.push_back(j);
    }
    const eval::SeedAggregate agg = eval::Aggregate(metrics);
    const nlohmann::json out = {
        {"env", args.env},
        {"algo", "rs-diffuser"},
        {"risk", risk_spec},
        {"scale", options.sampler.guide_scale},
        {"sampler", {{"kind", options.sampler.kind}, {"steps", options.sampler.steps}, {"eta", options.sampler.eta}}},
        {"guide_norm", options.sampler.guide_norm},
        {"candidates", options.candidates},
        {"ranking_critic", args.rank_with.empty() ? args.run : args.rank_with},
        {"ranking_critic_kind", ranking_kind},
        {"execute", options.execute},
        {"episodes", args.episodes},
        {"eval_seed", args.eval_seed},
        {"train_steps", run_config.GetInt("train.steps", 0)},
        {"checkpoint_steps", checkpoints.steps},
        // Results repeat bit for bit on the same machine with the same BLAS kernels.
        {"blas_kernel", nn::BlasKernelName()},
        {"inference_kernels", options.fused ? std::string("fused-") + nn::PackedKernelName(nn::ActivePackedKernel())
                                            : std::string("libtorch")},
        {"inference_products", options.products},
        {"bf16_kernel", options.products == "bf16" ? nn::Bf16KernelName(nn::ActiveBf16Kernel()) : "none"},
        {"per_seed", per_seed},
        {"aggregate", eval::ToJson(agg)},
        {"cost",
         {{"ms_per_decision", ms_per_decision},
          {"decisions", decisions},
          {"denoiser_calls_per_batched_decision", runs.front().policy_calls > 0 ? static_cast<double>(denoiser_calls) / (static_cast<double>(runs.front().policy_calls) * seeds.size()) : 0.0},
          {"guide_calls_per_batched_decision", runs.front().policy_calls > 0 ? static_cast<double>(guide_calls) / (static_cast<double>(runs.front().policy_calls) * seeds.size()) : 0.0}}}};
    WriteEvalOutputs(run, args, env_config, risk_spec, seeds, runs, out);
    if (args.calibration) {
      WriteCalibration(EvalDir(run, args) / "calibration" / (eval::RiskFileStem(risk_spec) + ".json"), risk_spec, args,
                       seeds, {all_calibrations.begin() + r * seeds.size(), all_calibrations.begin() + (r + 1) * seeds.size()});
    }
    table += TableRow(risk_spec, options.sampler.guide_scale, agg);
  }
  std::cout << table;
  if (!eval::GnuplotAvailable()) std::cout << "(no pictures: gnuplot is not installed)\n";
  std::cout << "report: " << eval::WriteRunReport(run).string() << "\n";
}

}  // namespace

void RegisterEvalCommand(CLI::App& app, CommandRegistry& commands) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand("eval", "Evaluate every seed of a run; table, JSON, CSV, pictures, report.md");
  cmd->add_option("--run", args->run, "run directory (runs/NAME)")->required();
  cmd->add_option("--env", args->env, "environment name (e.g. risky-pointmass)")->required();
  cmd->add_option("--risk", args->risks, "risk spec or comma list: cvar:0.05,cvar:0.1,var:0.1,mean,upper:0.1,none")
      ->default_val("cvar:0.1");
  cmd->add_option("--scale", args->scale, "guidance scale w (default: the run's plan.scale)");
  cmd->add_option("--guide-norm", args->guide_norm,
                  "guidance step: none (the paper's gradient) or rms (each plan's gradient over its RMS; "
                  "default: the run's plan.guide_norm)");
  cmd->add_option("--episodes", args->episodes, "episodes per seed")->default_val(100)->check(AtLeastOne());
  cmd->add_option("--eval-seed", args->eval_seed, "seed of the evaluation episodes")->default_val(1000);
  cmd->add_option("--candidates", args->candidates, "plans per state ranked by rho (default: preset)")
      ->check(AtLeastOne());
  cmd->add_option("--steps", args->steps, "sampling steps (default: preset)")->check(AtLeastOne());
  cmd->add_option("--execute", args->execute, "planned actions executed per plan before replanning (default: preset)")
      ->check(AtLeastOne());
  cmd->add_option("--set", args->sets, "environment setting env.key=value (repeatable)");
  cmd->add_option("--model-xml", args->model_xml, "MJCF model with the robot's joint layout (MuJoCo envs)");
  cmd->add_option("--checkpoint", args->checkpoint,
                  "evaluate the checkpoint saved at this training step (default: each seed's latest); files go to "
                  "eval/step_<step>/")
      ->check(AtLeastOne());
  cmd->add_option("--threads", args->threads,
                  "intra-op threads per evaluation (default: the cores --jobs leaves over, e.g. 2 for a single "
                  "evaluation on 2 cores)")
      ->check(AtLeastOne());
  cmd->add_option("--jobs", args->jobs,
                  "(risk, seed) evaluations side by side (default: as many as the cores hold at "
                  "--threads each; 1: one after the other); the episodes are the same either way")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--kernels", args->kernels,
                  "planning kernels: fused (rsd's packed kernels) or libtorch (the modules); default: plan.fused")
      ->check(CLI::IsMember({"fused", "libtorch"}));
  cmd->add_option("--products", args->products,
                  "the fused planning path's products: fp32, or bf16 (BF16 operands, FP32 sums: AMX-BF16 tiles, "
                  "else AVX512-BF16; CPUs that have one); default: plan.products")
      ->check(CLI::IsMember({"fp32", "bf16"}));
  cmd->add_flag("--no-reference", args->no_reference, "with a risk list, do not add `none`");
  cmd->add_flag("--calibration", args->calibration,
                "also check the critic: its predicted return quantiles per plan against the discounted return that "
                "followed (eval/calibration/<risk>.json, a table in report.md; RS-Diffuser runs)");
  cmd->add_option("--out", args->out,
                  "write this evaluation's files into this folder instead of RUN/eval (RUN/eval/step_N with "
                  "--checkpoint); report.md keeps showing RUN/eval");
  cmd->add_option("--rank-with", args->rank_with,
                  "rank candidates with another run's critics (same data and horizon; seed S ranks for seed S)");
  commands.Add(cmd, [args, cmd] {
    args->scale_given = cmd->count("--scale") > 0;
    args->risk_given = cmd->count("--risk") > 0;
    RunEval(*args);
  });
}

}  // namespace rsd::cli
