#include "rsd/agents/rs_diffuser/trainer.h"

#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "rsd/agents/rank_agreement.h"
#include "rsd/agents/rs_diffuser/model_file.h"
#include "rsd/core/checksum.h"
#include "rsd/agents/rs_diffuser/rs_diffuser.h"
#include "rsd/core/atomic_file.h"
#include "rsd/core/error.h"
#include "rsd/core/log.h"
#include "rsd/core/rng.h"
#include "rsd/data/penalty_resampling.h"
#include "rsd/data/returns.h"
#include "rsd/data/window_sampler.h"
#include "rsd/distributed/gradient_averager.h"
#include "rsd/nn/packed_linear.h"
#include "rsd/nn/runtime.h"

namespace fs = std::filesystem;

namespace rsd::agents {
namespace {

constexpr const char* kLogHeader = "step,planner_loss,critic_loss,invdyn_loss,steps_per_s";
// With model.ranking_critic, one more column at the end.
constexpr const char* kLogHeaderWithRanker =
    "step,planner_loss,critic_loss,invdyn_loss,steps_per_s,ranking_critic_loss";

// Action bounds: declared in the dataset's metadata, else the range the data covers.
std::pair<double, double> ActionBounds(const data::OfflineDataset& d) {
  if (d.metadata.count("act_low") != 0 && d.metadata.count("act_high") != 0) {
    return {std::stod(d.metadata.at("act_low")), std::stod(d.metadata.at("act_high"))};
  }
  const auto [lo, hi] = std::minmax_element(d.actions.begin(), d.actions.end());
  return {*lo, *hi > *lo ? *hi : *lo + 1.0};
}

// Everything the loop mutates besides the model: optimizers and random-number streams.
struct TrainState {
  std::unique_ptr<torch::optim::Adam> planner_opt, critic_opt, invdyn_opt;
  std::unique_ptr<torch::optim::Adam> ranking_critic_opt;  // null unless the model has a ranking critic
  at::Generator generator;
  std::unique_ptr<data::WindowSampler> sampler;
  int64_t step = 0;
  // The losses summed since the last train_log.csv row: checkpointed, so a run resumed between
  // two log rows writes the same next row as one that never stopped.
  struct LogWindow {
    double planner = 0, critic = 0, invdyn = 0, ranking = 0;
    int64_t steps = 0;
  } window;
};

void SaveCheckpoint(const fs::path& run_dir, const RsDiffuser& model, TrainState& state) {
  const fs::path dir = CheckpointDir(run_dir, state.step);
  core::WriteAtomic(dir, [&](const fs::path& temp) {
    fs::create_directories(temp);
    WriteModelFile(temp, model);
    torch::serialize::OutputArchive archive;
    const auto save_opt = [&](const char* key, torch::optim::Adam& opt) {
      torch::serialize::OutputArchive sub;
      opt.save(sub);
      archive.write(key, sub);
    };
    save_opt("planner_opt", *state.planner_opt);
    save_opt("critic_opt", *state.critic_opt);
    save_opt("invdyn_opt", *state.invdyn_opt);
    if (state.ranking_critic_opt) save_opt("ranking_critic_opt", *state.ranking_critic_opt);
    archive.write("generator", state.generator.get_state());
    archive.save_to((temp / "train_state.pt").string());
    nlohmann::json meta = {{"step", state.step},
                           {"files", {{"train_state.pt", fs::file_size(temp / "train_state.pt")}}},
                           {"digests", {{"train_state.pt", core::FileDigest(temp / "train_state.pt")}}}};
    for (uint64_t word : state.sampler->rng().State()) meta["sampler_rng"].push_back(std::to_string(word));
    const TrainState::LogWindow& w = state.window;  // JSON numbers keep doubles exactly (17 digits)
    meta["log_window"] = {{"planner", w.planner}, {"critic", w.critic}, {"invdyn", w.invdyn},
                          {"ranking", w.ranking}, {"steps", w.steps}};
    core::WriteFileAtomic(temp / "train_state.json", meta.dump(2) + "\n");
  });
  MarkLatestCheckpoint(run_dir, state.step);
}

void LoadTrainState(const fs::path& dir, TrainState& state) {
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(core::ReadFile(dir / "train_state.json"));
    CheckFileSize(dir, "train_state.pt", meta.at("files").at("train_state.pt").get<uintmax_t>());
    // LibTorch can crash on a damaged archive of the right size (fuzz_model_file found it for model.pt).
    CheckFileDigest(dir, "train_state.pt", meta);
    state.step = meta.at("step");
    std::array<uint64_t, 4> words{};
    for (size_t i = 0; i < 4; ++i) words[i] = std::stoull(meta.at("sampler_rng").at(i).get<std::string>());
    state.sampler->rng().SetState(words);
    if (meta.contains("log_window")) {  // absent in checkpoints written before it was kept
      const nlohmann::json& w = meta.at("log_window");
      state.window = {w.at("planner").get<double>(), w.at("critic").get<double>(), w.at("invdyn").get<double>(),
                      w.at("ranking").get<double>(), w.at("steps").get<int64_t>()};
    }
  } catch (const nlohmann::json::exception& e) {
    RSD_FAIL("checkpoint {}: train_state.json is damaged ({})", dir.string(), e.what());
  }
  torch::serialize::InputArchive archive;
  LoadArchive(archive, dir / "train_state.pt");
  nn::GuardTorchLoad(fmt::format("checkpoint {}: train_state.pt is damaged", dir.string()), [&] {
    const auto load_opt = [&](const char* key, torch::optim::Adam& opt) {
      torch::serialize::InputArchive sub;
      archive.read(key, sub);
      opt.load(sub);
    };
    load_opt("planner_opt", *state.planner_opt);
    load_opt("critic_opt", *state.critic_opt);
    load_opt("invdyn_opt", *state.invdyn_opt);
    if (state.ranking_critic_opt) load_opt("ranking_critic_opt", *state.ranking_critic_opt);
    at::Tensor generator_state;
    archive.read("generator", generator_state);
    state.generator.set_state(generator_state);
  });
}


// The critic's [−1, 1] return scale when penalties are redrawn, fitted to the stored returns, the
// penalty-free ones (the highest any draw reaches) and four draws per row, so the scale covers what
// the critic will be trained on, not only the one draw the data holds. A running min/max: a
// 2-million-row dataset would otherwise hold 10 million returns at once just to find two numbers.
data::ReturnScale ResampledReturnScale(const std::vector<double>& rtg, const data::PenaltyResampler& resampler,
                                       uint64_t seed) {
  data::ReturnScale scale = data::ReturnScale::Fit(rtg);
  const auto widen = [&](double r) {
    scale.min = std::min(scale.min, r);
    scale.max = std::max(scale.max, r);
  };
  core::Rng rng(core::DeriveSeed(seed, "return-scale"));
  for (size_t row = 0; row < rtg.size(); ++row) {
    widen(resampler.BaseReturn(static_cast<int64_t>(row)));
    for (int k = 0; k < 4; ++k) widen(resampler.SampleReturn(static_cast<int64_t>(row), rng));
  }
  return scale;
}

// The weights the ranks compare (rank_agreement.h).
int64_t ModelWeightsDigest(RsDiffuser& model) {
  std::vector<const torch::nn::Module*> modules = {model.planner().get(), model.critic().get(),
                                                   model.invdyn().module().get()};
  if (model.ranking_critic()) modules.push_back(model.ranking_critic().get());
  return WeightsDigest(modules);
}

// Gradients travel in buckets of this size, all in flight together; at rsd's model sizes the
// whole model is one to a few buckets (the bench shape's 5.41 M parameters: 6).
constexpr double kBucketMiB = 4.0;

void CheckFinite(double value, const char* name, int64_t step) {
  RSD_CHECK(std::isfinite(value),
            "training step {}: the {} loss is {}; nothing was saved for this step. Lower train.lr, "
            "check the dataset for extreme values, or resume from the last checkpoint",
            step, name, value);
}

}  // namespace

void TruncateLog(const fs::path& path, int64_t step, const std::string& header) {
  std::string kept = header + "\n";
  if (fs::exists(path)) {
    std::istringstream in(core::ReadFile(path));
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      if (!line.empty() && std::stoll(line.substr(0, line.find(','))) <= step) kept += line + "\n";
    }
  }
  core::WriteFileAtomic(path, kept);
}

void CheckTrainingData(const data::OfflineDataset& dataset, const std::string& source,
                       const RsDiffuserOptions& options, const fs::path& run_dir, bool resume) {
  const TrainOptions& to = options.train;
  if (resume && HasCheckpoint(run_dir)) {
    const fs::path checkpoint = LatestCheckpoint(run_dir);
    const nlohmann::json model = nlohmann::json::parse(core::ReadFile(checkpoint / "model.json"), nullptr, false);
    RSD_CHECK(model.is_object() && model.contains("obs_dim") && model.contains("act_dim") &&
                  model.at("obs_dim").is_number_integer() && model.at("act_dim").is_number_integer(),
              "{}/model.json is not an rsd model file; the run cannot be resumed", checkpoint.string());
    const int obs_dim = model.at("obs_dim").get<int>();
    const int act_dim = model.at("act_dim").get<int>();
    RSD_CHECK(obs_dim == dataset.obs_dim && act_dim == dataset.act_dim,
              "dataset {} has observations of width {} and actions of width {}, but {} was trained with {} and {}; "
              "resume with the dataset it was trained on",
              source, dataset.obs_dim, dataset.act_dim, checkpoint.string(), obs_dim, act_dim);
  }
  RSD_CHECK(dataset.size() > 0, "dataset {} holds no transitions; collect or import data first", source);
  const auto need_column = [&](const char* column, const char* setting) {
    RSD_CHECK(dataset.infos.count(column) > 0,
              "dataset {} lacks the column infos/{}, which {} needs; re-create it with `rsd collect` or "
              "`rsd data import … --relabel` (they write it), or turn {} off",
              source, column, setting, setting);
  };
  if (to.resample_penalties) {
    for (const char* column : {"risky", "penalized", "penalty_shift"}) need_column(column, "train.resample_penalties");
  }
  if (to.critic_risky_fraction > 0.0) need_column("risky", "train.critic_risky_fraction");
  if (options.model.critic_risky_head > 0.0) need_column("risky", "model.critic_risky_head");

  // A window is horizon + 1 states; frames past an episode's end repeat its last state (the
  // padding of eq. 6's windows). Windows of episodes shorter than half a window are mostly padding:
  // when even the longest episode is that short, the planner would learn little but padding.
  int64_t longest = 0;
  for (const data::Episode& e : dataset.Episodes()) longest = std::max(longest, e.length());
  RSD_CHECK(2 * longest >= options.model.horizon + 1,
            "dataset {}: its longest episode has {} steps, so every plan window (model.horizon {} + 1 states) "
            "would be mostly padding; lower model.horizon to at most {} or use data with longer episodes",
            source, longest, options.model.horizon, std::max<int64_t>(2 * longest - 1, 1));

}

TrainSummary TrainRsDiffuser(const data::OfflineDataset& dataset, const RsDiffuserOptions& options,
                             const fs::path& run_dir, bool resume, distributed::ProcessGroup* group) {
  const TrainOptions& to = options.train;
  CheckTrainingData(dataset, "(the training data)", options, run_dir, resume);
  const int world = group != nullptr ? group->world_size() : 1;
  const int rank = group != nullptr ? group->rank() : 0;
  const bool writer = rank == 0;  // the rank that writes the log and the checkpoints
  const int64_t local_rows = RowsPerRank(to.batch, group);
  nn::ConfigureRuntime(nn::ResolveThreads(to.threads));
  nn::SetTrainingProducts(nn::ParseProducts(to.products));  // throws on a CPU without BF16 products
  if (to.products != "fp32") {
    spdlog::info("training products: {} ({})", to.products, nn::Bf16KernelName(nn::ActiveBf16Kernel()));
  }
  const std::vector<double> rtg = data::DiscountedReturnsToGo(dataset, options.model.gamma);
  std::optional<data::PenaltyResampler> resampler;
  if (to.resample_penalties) {
    resampler = data::PenaltyResampler::Fit(dataset, options.model.gamma, to.penalty_probability);
    spdlog::info("critic targets: penalties redrawn on {} risky rows with p = {:.4f} ({} fired in the data{})",
                 resampler->risky_rows(), resampler->probability(), resampler->penalized_rows(),
                 std::isnan(to.penalty_probability) ? ", p is their rate" : ", p set by train.penalty_probability");
  }

  std::unique_ptr<RsDiffuser> model;
  fs::path resume_dir;
  if (resume) {
    resume_dir = LatestCheckpoint(run_dir);
    model = std::make_unique<RsDiffuser>(ReadModelFile(resume_dir));  // widths checked above
  } else {
    TaskShape shape;
    shape.obs_dim = dataset.obs_dim;
    shape.act_dim = dataset.act_dim;
    std::tie(shape.act_low, shape.act_high) = ActionBounds(dataset);
    shape.normalizer = data::Normalizer::Fit(dataset.observations, dataset.obs_dim);
    shape.return_scale = resampler ? ResampledReturnScale(rtg, *resampler, to.seed) : data::ReturnScale::Fit(rtg);
    model = std::make_unique<RsDiffuser>(options.model, std::move(shape),
                                         core::DeriveSeed(to.seed, "init"));
  }

  TrainState state;
  const auto adam = [&](const std::vector<at::Tensor>& params) {
    return std::make_unique<torch::optim::Adam>(params, torch::optim::AdamOptions(to.lr));
  };
  state.planner_opt = adam(model->planner()->parameters());
  state.critic_opt = adam(model->critic()->parameters());
  state.invdyn_opt = adam(model->invdyn().module()->parameters());
  const critic::QuantileCritic ranking_critic = model->ranking_critic();
  if (ranking_critic) state.ranking_critic_opt = adam(ranking_critic->parameters());
  state.generator = at::detail::createCPUGenerator(core::DeriveSeed(to.seed, "noise"));
  state.sampler = std::make_unique<data::WindowSampler>(dataset, options.model.horizon, rtg,
                                                        model->shape().normalizer,
                                                        core::DeriveSeed(to.seed, "data"));
  if (resampler) state.sampler->ResamplePenalties(*resampler);
  const bool emphasize = to.critic_risky_fraction > 0.0;
  const bool risky_head = model->options().critic_risky_head > 0.0;
  const auto risky = dataset.infos.find("risky");
  if (emphasize || risky_head) {
    RSD_CHECK(risky != dataset.infos.end(),
              "train.critic_risky_fraction and model.critic_risky_head need infos/risky in the dataset; "
              "collect it with rsd collect or set both to 0");
  }
  if (risky_head) state.sampler->SetFrameFlags(risky->second);
  if (emphasize) {
    state.sampler->EmphasizeFlaggedWindows(risky->second, to.critic_risky_fraction);
    spdlog::info("critic batches: {:.0f}% from the {} windows ({:.1f}% of rows) that show a risky row",
                 100.0 * to.critic_risky_fraction, state.sampler->flagged_windows().size(),
                 100.0 * static_cast<double>(state.sampler->flagged_windows().size()) /
                     static_cast<double>(dataset.size()));
  }
  if (resume) LoadTrainState(resume_dir, state);
  std::optional<distributed::GradientAverager> averager;
  if (group != nullptr) {
    CheckRanksAgree(*group, {static_cast<int64_t>(to.seed), to.steps, to.batch, state.step, DatasetDigest(dataset),
                             ModelWeightsDigest(*model)});
    averager.emplace(*group, kBucketMiB);
    averager->AddGroup(model->planner()->parameters());
    averager->AddGroup(model->critic()->parameters());
    averager->AddGroup(model->invdyn().module()->parameters());
    if (ranking_critic) averager->AddGroup(ranking_critic->parameters());
    if (writer) {
      spdlog::info("data-parallel: {} processes, {} of the {} rows each; {:.2f} M parameters averaged per step",
                   world, local_rows, to.batch, static_cast<double>(averager->parameters()) / 1e6);
    }
  }
  TrainSummary summary;
  summary.first_step = state.step;
  const fs::path log_path = run_dir / "train_log.csv";
  if (writer) TruncateLog(log_path, state.step, ranking_critic ? kLogHeaderWithRanker : kLogHeader);

  std::optional<core::ProgressLine> progress;  // rank 0's terminal only
  if (writer) progress.emplace("train", to.steps);
  const auto started = std::chrono::steady_clock::now();
  TrainState::LogWindow& window = state.window;
  auto window_start = std::chrono::steady_clock::now();
  while (state.step < to.steps) {
    // Every rank draws the whole batch (the same rows and random streams as one process would)
    // and keeps its own rows.
    data::PlanBatch batch = state.sampler->Sample(static_cast<int>(to.batch));
    std::optional<data::PlanBatch> critic_batch;
    if (emphasize) critic_batch = state.sampler->SampleEmphasized(static_cast<int>(to.batch));
    if (world > 1) {
      batch = batch.Rows(rank * local_rows, local_rows);
      if (critic_batch) critic_batch = critic_batch->Rows(rank * local_rows, local_rows);
    }
    state.planner_opt->zero_grad();
    state.critic_opt->zero_grad();
    state.invdyn_opt->zero_grad();
    if (ranking_critic) state.ranking_critic_opt->zero_grad();
    const Losses losses =
        model->ComputeLossesAndGradients(batch, state.generator, critic_batch ? &*critic_batch : nullptr,
                                         to.row_groups);
    const int64_t step = state.step + 1;
    double planner_loss = losses.planner.item<double>();
    double critic_loss = losses.critic.item<double>();
    double invdyn_loss = losses.invdyn.item<double>();
    double ranking_loss = ranking_critic ? losses.ranking_critic.item<double>() : 0.0;
    if (averager) {
      // The inverse dynamics' loss is a mean over the rows with a successor: weigh by their count.
      const double successors = batch.has_next.sum().item<double>();
      std::vector<double> weights = {1.0, 1.0, successors};
      if (ranking_critic) weights.push_back(1.0);
      const std::vector<double> sums = averager->Average(
          weights, {planner_loss, critic_loss, invdyn_loss * successors, successors, ranking_loss});
      planner_loss = sums[0] / world;  // the global batch's losses, for the checks and the log
      critic_loss = sums[1] / world;
      invdyn_loss = sums[3] > 0 ? sums[2] / sums[3] : 0.0;
      ranking_loss = sums[4] / world;
    }
    // After the all-reduce, so that every rank stops at the same step with the same message.
    CheckFinite(planner_loss, "planner", step);
    CheckFinite(critic_loss, "critic", step);
    CheckFinite(invdyn_loss, "inverse-dynamics", step);
    if (ranking_critic) CheckFinite(ranking_loss, "ranking critic", step);
    if (to.grad_clip > 0) {
      torch::nn::utils::clip_grad_norm_(model->planner()->parameters(), to.grad_clip);
      torch::nn::utils::clip_grad_norm_(model->critic()->parameters(), to.grad_clip);
      torch::nn::utils::clip_grad_norm_(model->invdyn().module()->parameters(), to.grad_clip);
      if (ranking_critic) torch::nn::utils::clip_grad_norm_(ranking_critic->parameters(), to.grad_clip);
    }
    state.planner_opt->step();
    state.critic_opt->step();
    state.invdyn_opt->step();
    if (ranking_critic) state.ranking_critic_opt->step();
    model->UpdateEma(to.ema_decay, step);
    state.step = step;

    window.planner += planner_loss;
    window.critic += critic_loss;
    window.invdyn += invdyn_loss;
    window.ranking += ranking_loss;
    ++window.steps;
    if (writer && (step % to.log_every == 0 || step == to.steps)) {
      const auto now = std::chrono::steady_clock::now();
      const double seconds = std::chrono::duration<double>(now - window_start).count();
      const double n = static_cast<double>(window.steps);
      summary.planner_loss = window.planner / n;
      summary.critic_loss = window.critic / n;
      summary.invdyn_loss = window.invdyn / n;
      summary.ranking_critic_loss = window.ranking / n;
      std::ofstream log(log_path, std::ios::app);
      log << fmt::format("{},{:.6g},{:.6g},{:.6g},{:.3f}", step, summary.planner_loss, summary.critic_loss,
                         summary.invdyn_loss, n / std::max(seconds, 1e-9));
      log << (ranking_critic ? fmt::format(",{:.6g}\n", summary.ranking_critic_loss) : std::string("\n"));
      window = {};
      window_start = now;
    }
    if (progress) {
      progress->Update(step, fmt::format("plan {:.4f} critic {:.4f} invdyn {:.4f}{}", summary.planner_loss,
                                        summary.critic_loss, summary.invdyn_loss,
                                        ranking_critic ? fmt::format(" rank {:.4f}", summary.ranking_critic_loss)
                                                       : std::string()));
    }
    if (step % to.checkpoint_every == 0 || step == to.steps) {
      if (group != nullptr) group->CheckAgree(fmt::format("the weights at step {}", step), ModelWeightsDigest(*model));
      if (writer) SaveCheckpoint(run_dir, *model, state);
    }
  }
  if (progress) progress->Finish();
  summary.last_step = state.step;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (group != nullptr) {
    summary.comm_seconds = group->comm_seconds();
    group->Barrier();  // rank 0's last checkpoint is written before any rank reports success
  }
  return summary;
}

}  // namespace rsd::agents
