#include "rsd/envs/vector_env.h"

#include <algorithm>
#include <thread>

#include "rsd/core/error.h"
#include "rsd/core/rng.h"

namespace rsd::envs {

VectorEnv::VectorEnv(const std::string& name, core::Config& config, int copies) {
  RSD_CHECK(copies >= 1, "a VectorEnv needs at least one copy, got {}", copies);
  for (int i = 0; i < copies; ++i) envs_.push_back(MakeEnv(name, config));
  done_.assign(copies, false);
  // env.threads = 0 (default) picks: every core for physics-heavy copies, else inline stepping
  // (a PointMass step costs less than waking a thread).
  int threads = static_cast<int>(config.GetInt("env.threads", 0));
  RSD_CHECK(threads >= 0, "env.threads must be 0 (automatic) or a positive count, got {}", threads);
  if (threads == 0) {
    threads = spec().parallel_step ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency())) : 1;
  }
  pool_ = std::make_unique<core::ThreadPool>(std::min(threads, copies));
}

VectorEnv::~VectorEnv() = default;

std::vector<std::vector<double>> VectorEnv::Reset(uint64_t seed) {
  std::vector<std::vector<double>> obs;
  obs.resize(size());
  pool_->ParallelFor(size(), [&](int i) { obs[i] = envs_[i]->Reset(core::DeriveSeed(seed, "env", i)); });
  std::fill(done_.begin(), done_.end(), false);
  return obs;
}

std::vector<StepResult> VectorEnv::Step(const std::vector<std::vector<double>>& actions) {
  RSD_CHECK(static_cast<int>(actions.size()) == size(), "VectorEnv of {} copies got {} actions",
            size(), actions.size());
  std::vector<StepResult> results(size());
  // Each copy touches only its own env and result slot; done_ (a packed vector<bool>) is updated
  // afterwards on this thread.
  pool_->ParallelFor(size(), [&](int i) {
    if (!done_[i]) results[i] = envs_[i]->Step(actions[i]);
  });
  for (int i = 0; i < size(); ++i) {
    if (!done_[i]) done_[i] = results[i].terminated || results[i].truncated;
  }
  return results;
}

bool VectorEnv::all_done() const { return std::all_of(done_.begin(), done_.end(), [](bool d) { return d; }); }

}  // namespace rsd::envs
