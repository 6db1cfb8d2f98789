// VectorEnv: N copies of an environment stepped as one batch, so evaluation plans for every live
// episode in one call. Copy i's episodes are seeded by DeriveSeed(seed, "env", i): the batch is
// reproducible, and each copy's stream is independent of how many copies run beside it.
//
//   rsd::envs::VectorEnv envs("risky-pointmass", config, /*copies=*/100);
//   auto obs = envs.Reset(seed);                 // [N][obs_dim]
//   auto steps = envs.Step(actions);             // actions [N][act_dim]; finished copies stay done
//
// MuJoCo copies share one read-only mjModel and step on a thread pool (env.threads); results do
// not depend on the thread count, since each copy owns its state and random stream.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "rsd/core/thread_pool.h"
#include "rsd/envs/env.h"

namespace rsd::envs {

class VectorEnv {
 public:
  // Reads env.threads (0: automatic) besides the environment's own env.* settings.
  VectorEnv(const std::string& name, core::Config& config, int copies);
  ~VectorEnv();
  int threads() const { return pool_->threads(); }

  int size() const { return static_cast<int>(envs_.size()); }
  const EnvSpec& spec() const { return envs_.front()->spec(); }
  Env& at(int i) { return *envs_[i]; }

  std::vector<std::vector<double>> Reset(uint64_t seed);
  // Steps every copy whose episode is still running; done() copies are skipped (their result is
  // returned empty with terminated/truncated unchanged).
  std::vector<StepResult> Step(const std::vector<std::vector<double>>& actions);
  bool done(int i) const { return done_[i]; }
  bool all_done() const;

 private:
  std::vector<std::unique_ptr<Env>> envs_;
  std::vector<bool> done_;
  std::unique_ptr<core::ThreadPool> pool_;  // steps the copies; copy i always on the same thread
};

}  // namespace rsd::envs
