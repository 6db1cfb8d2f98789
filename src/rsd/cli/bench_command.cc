// `rsd bench`: times the hot paths in-process on fixed shapes (warm-up, then the median of several
// repetitions) and prints one JSON line, so figures compare across versions and implementations.
//   --what train   one planner update: DiT d_model 256, 2 blocks, 8 heads, H = 32 (33 frames),
//                  ε-loss with frame 0 inpainted, Adam; the batch's rows in --row-groups groups
//                  side by side, as `rsd train` steps (train.row_groups)      → train_step_ms
//   --what critic  one quantile-critic update, same trunk, 32 quantiles, Huber → critic_step_ms
//   --what plan    one guided decision: DDIM 20 steps, CVaR_0.1 gradient each step, --plans P → plan_ms
//   --what eval    100 Risky PointMass episodes with batched planning           → decisions_per_s
//   --what sgemm   the machine's single-precision matrix-product rate          → gflops
//   --what env     --env NAME: environment steps per second, one copy and a VectorEnv of
//                  --copies on --threads, next to MuJoCo's own mj_step rate     → env_steps_per_s
// Every line names the CPU, its vector features and the kernels in use. train, critic and plan also
// give their FLOP floor: the workload's matrix-product FLOPs at the rate this machine's sgemm
// reaches at the same thread count (`--what sgemm`, measured in the same run) — flop_floor_ms —
// and how many floors the measured time is (times_floor; issue #21 asks ≤ 1.5 for the 1-plan
// decision). Attention softmax, normalisation and the elementwise work count as overhead.
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "rsd/agents/rs_diffuser/rs_diffuser.h"
#include "rsd/cli/commands.h"
#include "rsd/nn/packed_linear.h"
#include "rsd/nn/parallel_bands.h"
#include "rsd/core/error.h"
#include "rsd/core/machine.h"
#include "rsd/critic/quantile_critic.h"
#include "rsd/critic/risk_guide.h"
#include "rsd/diffusion/plan_noising.h"
#include "rsd/diffusion/sampler.h"
#include "rsd/envs/mujoco/mujoco_env.h"
#include "rsd/envs/vector_env.h"
#include "rsd/eval/rollout.h"
#include "rsd/nn/dit.h"
#include "rsd/nn/runtime.h"

namespace rsd::cli {
namespace {

struct BenchArgs {
  std::string what = "plan";
  std::string kernels = "fused";  // plan/eval: fused DiT path or the LibTorch modules
  std::string products = "fp32";  // FP32 or BF16 products (nn/packed_linear.h)
  int threads = 1;
  int batch = 256;
  int obs_dim = 4;
  int plans = 1;
  int repeats = 5;
  int warmup = 2;
  int d_model = 256;
  int depth = 2;
  int heads = 8;
  int horizon = 32;
  int row_groups = 2;  // train: the trainer's default (TrainOptions::row_groups)
  std::string env = "risky-hopper";
  int copies = 16;
};

double MedianMs(int warmup, int repeats, const std::function<void()>& work) {
  for (int i = 0; i < warmup; ++i) work();
  std::vector<double> ms;
  for (int i = 0; i < repeats; ++i) {
    const auto start = std::chrono::steady_clock::now();
    work();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

// The single-precision matrix-product rate of LibTorch's BLAS at the intra-op thread count (1024³).
double SgemmGflops(int warmup, int repeats) {
  const int64_t n = 1024;
  const at::Tensor x = torch::randn({n, n}), y = torch::randn({n, n});
  nn::SetBlasThreads(at::get_num_threads());  // the machine's rate on every thread the run has
  const double ms = MedianMs(warmup, repeats, [&] { (void)x.matmul(y); });
  nn::SetBlasThreads(1);
  return 2.0 * n * n * n / (ms * 1e6);
}

// A measured workload's rate (gflops) and FLOP floor: its flops at the sgemm rate, and the measured
// time in floors.
void AddRates(nlohmann::json& out, double flops, double ms, const BenchArgs& a) {
  const double peak = SgemmGflops(a.warmup, a.repeats);
  const double floor_ms = flops / (peak * 1e6);
  out["gflops"] = flops / (ms * 1e6);
  out["sgemm_gflops"] = peak;
  out["flop_floor_ms"] = floor_ms;
  out["times_floor"] = ms / floor_ms;
}

nn::DitOptions Dit(const BenchArgs& a) {
  nn::DitOptions o;
  o.in_dim = a.obs_dim;
  o.frames = a.horizon + 1;
  o.d_model = a.d_model;
  o.depth = a.depth;
  o.heads = a.heads;
  o.fast_linear = a.kernels != "libtorch";  // train/critic: FastLinear's packed products, or torch's
  return o;
}

// Multiply-adds of one DiT trunk forward pass over B plans (matrix products only, ×2 for FLOPs).
double DitForwardFlops(const nn::DitOptions& o, int64_t b) {
  const double t = static_cast<double>(o.frames), d = static_cast<double>(o.d_model);
  const double per_block = t * (3 * d * d + d * d + 2 * o.mlp_ratio * d * d) + 2 * t * t * d + 6 * d * d;
  const double time_embedding = (d / 4) * d + d * d;
  return 2.0 * b * (o.depth * per_block + t * o.in_dim * d + time_embedding + t * d * o.in_dim + 2 * d * d);
}

// Steps per second of one environment copy, of a VectorEnv, and (MuJoCo robots) of bare mj_step
// on the same model. Actions are uniform in the bounds; finished episodes are reset.
nlohmann::json BenchEnv(const BenchArgs& a) {
  nlohmann::json out = {{"what", "env"}, {"env", a.env}, {"copies", a.copies}, {"threads", a.threads}};
  core::Config config;
  std::unique_ptr<envs::Env> env = envs::MakeEnv(a.env, config);
  const envs::EnvSpec spec = env->spec();
  core::Rng rng(0);
  auto random_action = [&] {
    std::vector<double> act(spec.act_dim);
    for (double& v : act) v = rng.Uniform(spec.act_low, spec.act_high);
    return act;
  };
  const int single_steps = 2000;
  uint64_t episode = 0;
  env->Reset(episode);
  const double single_ms = MedianMs(a.warmup, a.repeats, [&] {
    for (int i = 0; i < single_steps; ++i) {
      const envs::StepResult r = env->Step(random_action());
      if (r.terminated || r.truncated) env->Reset(++episode);
    }
  });
  out["env_steps_per_s"] = single_steps / (single_ms / 1000.0);

  core::Config vector_config;
  vector_config.Override(fmt::format("env.threads={}", a.threads));
  envs::VectorEnv vec(a.env, vector_config, a.copies);
  std::vector<std::vector<double>> actions(a.copies);
  const int vector_steps = std::max(1, single_steps / a.copies);
  vec.Reset(0);
  uint64_t round = 0;
  int64_t stepped = 0;  // copies actually stepped (finished copies wait for the batch's reset)
  std::vector<double> rates;
  MedianMs(a.warmup, a.repeats, [&] {
    stepped = 0;
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < vector_steps; ++i) {
      for (auto& act : actions) act = random_action();
      for (const envs::StepResult& r : vec.Step(actions)) stepped += r.obs.empty() ? 0 : 1;
      if (vec.all_done()) vec.Reset(++round);
    }
    rates.push_back(stepped / std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  });
  std::sort(rates.begin() + a.warmup, rates.end());
  out["vector_env_steps_per_s"] = rates[a.warmup + (rates.size() - a.warmup) / 2];
  out["vector_threads"] = vec.threads();

  if (auto* mj = dynamic_cast<envs::MujocoEnv*>(env.get())) {
    const mjModel& m = mj->model();
    mjData* d = mj_makeData(&m);
    mj_resetData(&m, d);
    const int physics_steps = single_steps * mj->frame_skip();
    const double mj_ms = MedianMs(a.warmup, a.repeats, [&] {
      for (int i = 0; i < physics_steps; ++i) {
        for (int u = 0; u < m.nu; ++u) d->ctrl[u] = rng.Uniform(spec.act_low, spec.act_high);
        mj_step(&m, d);
        if (d->warning[mjWARN_BADQACC].number > 0) mj_resetData(&m, d);
      }
    });
    mj_deleteData(d);
    out["frame_skip"] = mj->frame_skip();
    out["mj_step_per_s"] = physics_steps / (mj_ms / 1000.0);
    // An env step is frame_skip mj_steps plus observation, reward and bookkeeping. The bare loop
    // never resets, so a fallen robot (more contacts) can make it slower than the env: then this
    // is negative.
    out["env_step_overhead"] = (single_ms / single_steps) / (mj_ms / physics_steps * mj->frame_skip()) - 1.0;
  }
  return out;
}

nlohmann::json RunBench(const BenchArgs& a) {
  if (a.what == "env") return BenchEnv(a);
  nn::ConfigureRuntime(a.threads);
  RSD_CHECK(a.row_groups >= 1, "--row-groups {} is not a group count; use 1 (the whole batch at once) or more",
            a.row_groups);
  RSD_CHECK(a.kernels == "fused" || a.kernels == "fused-avx2" || a.kernels == "libtorch",
            "--kernels '{}' is unknown; use fused, fused-avx2 or libtorch", a.kernels);
  if (a.kernels == "fused-avx2") nn::SetPackedKernel(nn::PackedKernel::kAvx2);
  // libtorch: no rsd product anywhere — FastLinear inside the modules falls back to torch's Linear.
  if (a.kernels == "libtorch") nn::SetPackedKernel(nn::PackedKernel::kBlas);
  // --products is training's precision for train/critic, the planning path's for plan/eval
  // (SetPlanOptions applies it there): each refuses a CPU without its BF16 kernel.
  const nn::Products products = nn::ParseProducts(a.products, "--products");
  if (a.what == "train" || a.what == "critic") nn::SetTrainingProducts(products);
  RSD_CHECK(a.products == "fp32" || a.kernels != "libtorch", "--products {} needs rsd's kernels (--kernels fused); "
            "the LibTorch modules run FP32 only", a.products);
  torch::manual_seed(0);
  at::Generator gen = at::detail::createCPUGenerator(0);
  const diffusion::NoiseSchedule schedule{diffusion::ScheduleOptions{}};
  nlohmann::json out = {{"what", a.what}, {"threads", a.threads}, {"obs_dim", a.obs_dim},
                        {"d_model", a.d_model}, {"depth", a.depth}, {"heads", a.heads},
                        {"frames", a.horizon + 1}, {"repeats", a.repeats},
                        {"blas_kernel", nn::BlasKernelName()}, {"cpu", core::CpuModel()},
                        {"cpu_features", core::CpuVectorFeatures()}};
  if (a.products == "bf16") out["bf16_kernel"] = nn::Bf16KernelName(nn::ActiveBf16Kernel());
  if (a.what == "sgemm") {
    out["n"] = 1024;
    out["gflops"] = SgemmGflops(a.warmup, a.repeats);
  } else if (a.what == "train") {
    nn::DitDenoiser planner(Dit(a));
    torch::optim::Adam adam(planner->parameters(), torch::optim::AdamOptions(3e-4));
    const at::Tensor plans = torch::randn({a.batch, a.horizon + 1, a.obs_dim});
    const std::vector<at::Tensor> params = planner->parameters();
    const int64_t groups = std::clamp<int64_t>(a.row_groups, 1, a.batch);
    const double ms = MedianMs(a.warmup, a.repeats, [&] {
      const diffusion::NoisedPlans n = diffusion::NoisePlans(schedule, plans, gen);
      adam.zero_grad();
      if (groups == 1) {
        diffusion::MaskedEpsilonLoss(planner->forward(n.x_t, n.t), n.noise).backward();
      } else {
        // As the trainer's row groups (docs/ARCHITECTURE.md, "Row groups"): each group's mean loss
        // differentiated on its own thread, the gradients weighted by the group's share of the rows.
        const auto first_row = [&](int64_t g) { return g * a.batch / groups; };
        std::vector<std::vector<at::Tensor>> grads(groups);
        nn::ForEachTask(groups, [&](int64_t g) {
          const int64_t first = first_row(g), count = first_row(g + 1) - first;
          const at::Tensor loss = diffusion::MaskedEpsilonLoss(
              planner->forward(n.x_t.narrow(0, first, count), n.t.narrow(0, first, count)),
              n.noise.narrow(0, first, count));
          grads[g] = torch::autograd::grad({loss}, params, {}, false, false, /*allow_unused=*/true);
        });
        for (size_t i = 0; i < params.size(); ++i) {
          at::Tensor sum;
          for (int64_t g = 0; g < groups; ++g) {
            if (!grads[g][i].defined()) continue;
            const at::Tensor term = grads[g][i] * (static_cast<double>(first_row(g + 1) - first_row(g)) / a.batch);
            sum = sum.defined() ? sum.add_(term) : term;
          }
          if (sum.defined()) params[i].mutable_grad() = sum;
        }
      }
      adam.step();
    });
    out["batch"] = a.batch;
    out["kernels"] = a.kernels;
    out["products"] = a.products;
    out["row_groups"] = groups;
    out["train_step_ms"] = ms;
    AddRates(out, 3.0 * DitForwardFlops(Dit(a), a.batch), ms, a);  // forward + 2× backward
  } else if (a.what == "critic") {
    critic::QuantileCriticOptions co;
    co.trunk = Dit(a);
    critic::QuantileCritic critic(co);
    torch::optim::Adam adam(critic->parameters(), torch::optim::AdamOptions(3e-4));
    const at::Tensor plans = torch::randn({a.batch, a.horizon + 1, a.obs_dim});
    const at::Tensor returns = torch::rand({a.batch}) * 2 - 1;
    const double ms = MedianMs(a.warmup, a.repeats, [&] {
      const diffusion::NoisedPlans n = diffusion::NoisePlans(schedule, plans, gen);
      const at::Tensor loss = critic::QuantileHuberLoss(critic->forward(n.x_t, n.t), returns, 1.0);
      adam.zero_grad();
      loss.backward();
      adam.step();
    });
    out["batch"] = a.batch;
    out["kernels"] = a.kernels;
    out["products"] = a.products;
    out["critic_step_ms"] = ms;
    AddRates(out, 3.0 * DitForwardFlops(Dit(a), a.batch), ms, a);
  } else if (a.what == "plan" || a.what == "eval") {
    agents::ModelOptions mo;
    mo.horizon = a.horizon;
    mo.planner_d_model = mo.critic_d_model = a.d_model;
    mo.planner_depth = mo.critic_depth = a.depth;
    mo.planner_heads = mo.critic_heads = a.heads;
    agents::TaskShape shape{a.obs_dim, 2, -0.1, 0.1,
                            data::Normalizer(std::vector<float>(a.obs_dim, 0.5F), std::vector<float>(a.obs_dim, 0.3F)),
                            data::ReturnScale{-100, 0}};
    if (a.what == "eval") shape.obs_dim = 4;
    agents::RsDiffuser model(mo, shape, 0);
    agents::PlanOptions po;
    po.risk = "cvar:0.1";
    po.sampler.guide_scale = 1.0;
    po.fused = a.kernels != "libtorch";
    po.products = a.products;  // the fused path's products (SetPlanOptions applies them)
    out["kernels"] = a.kernels;
    out["products"] = a.products;
    if (po.fused) out["packed_kernel"] = nn::PackedKernelName(nn::ActivePackedKernel());
    model.SetPlanOptions(po);
    if (a.what == "plan") {
      const at::Tensor obs = torch::rand({a.plans, a.obs_dim});
      const double ms = MedianMs(a.warmup, a.repeats, [&] { (void)model.Plan(obs); });
      out["plans"] = a.plans;
      out["plan_ms"] = ms;
      // Per step: a denoiser forward, a critic forward and an input-only backward (≈ one more
      // forward: no weight gradients); then one ranking forward of the critic.
      AddRates(out, (20 * 3 + 1) * DitForwardFlops(Dit(a), a.plans), ms, a);
    } else {
      core::Config env_config;
      const eval::EvalRun run = eval::RunEpisodes("risky-pointmass", env_config, model, 100, 0);
      out["episodes"] = 100;
      out["decisions"] = run.decisions;
      out["batched_calls"] = run.policy_calls;
      out["seconds"] = run.seconds;
      out["decisions_per_s"] = static_cast<double>(run.decisions) / run.seconds;
      out["note"] = "untrained weights: episode lengths, not the cost per call, differ from a trained model";
    }
  } else {
    RSD_FAIL("--what '{}' is unknown; use train, critic, plan, eval, sgemm or env", a.what);
  }
  return out;
}

}  // namespace

void RegisterBenchCommand(CLI::App& app, CommandRegistry& commands) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand("bench", "Time the hot paths on fixed shapes; prints one JSON line");
  cmd->add_option("--what", a->what, "train, critic, plan, eval, sgemm or env")->default_val("plan");
  cmd->add_option("--env", a->env, "with --what env: the environment")->default_val("risky-hopper");
  cmd->add_option("--copies", a->copies, "with --what env: VectorEnv copies")->default_val(16);
  cmd->add_option("--threads", a->threads, "intra-op threads")->default_val(1);
  cmd->add_option("--kernels", a->kernels,
                  "fused (the default: rsd's packed kernels, the best this CPU runs; for train/critic the "
                  "FastLinear products), fused-avx2, or libtorch (LibTorch's modules and products only)")
      ->default_val("fused");
  cmd->add_option("--products", a->products,
                  "fp32 (the default) or bf16: BF16 operands with FP32 sums for the fused planning path's "
                  "products or training's (AMX-BF16 tiles, else AVX512-BF16)")
      ->default_val("fp32");
  cmd->add_option("--batch", a->batch, "training batch")->default_val(256);
  cmd->add_option("--obs-dim", a->obs_dim, "state width")->default_val(4);
  cmd->add_option("--plans", a->plans, "plans per guided decision")->default_val(1);
  cmd->add_option("--repeats", a->repeats, "timed repetitions (median reported)")->default_val(5);
  cmd->add_option("--warmup", a->warmup, "untimed repetitions first")->default_val(2);
  cmd->add_option("--d-model", a->d_model, "DiT width")->default_val(256);
  cmd->add_option("--depth", a->depth, "DiT blocks")->default_val(2);
  cmd->add_option("--heads", a->heads, "attention heads")->default_val(8);
  cmd->add_option("--horizon", a->horizon, "plan horizon H")->default_val(32);
  cmd->add_option("--row-groups", a->row_groups,
                  "train: the batch's rows in this many groups, one thread each (default 2, as rsd train)")
      ->default_val(2);
  commands.Add(cmd, [a] { std::cout << RunBench(*a).dump() << "\n"; });
}

}  // namespace rsd::cli
