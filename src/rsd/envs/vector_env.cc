#include "rsd/envs/vector_env.h"

#include <algorithm>

#include "rsd/core/error.h"
#include "rsd/core/rng.h"

namespace rsd::envs {

VectorEnv::VectorEnv(const std::string& name, core::Config& config, int copies) {
  RSD_CHECK(copies >= 1, "a VectorEnv needs at least one copy, got {}", copies);
  for (int i = 0; i < copies; ++i) envs_.push_back(MakeEnv(name, config));
  done_.assign(copies, false);
}

std::vector<std::vector<double>> VectorEnv::Reset(uint64_t seed) {
  std::vector<std::vector<double>> obs;
  for (int i = 0; i < size(); ++i) obs.push_back(envs_[i]->Reset(core::DeriveSeed(seed, "env", i)));
  std::fill(done_.begin(), done_.end(), false);
  return obs;
}

std::vector<StepResult> VectorEnv::Step(const std::vector<std::vector<double>>& actions) {
  RSD_CHECK(static_cast<int>(actions.size()) == size(), "VectorEnv of {} copies got {} actions",
            size(), actions.size());
  std::vector<StepResult> results(size());
  for (int i = 0; i < size(); ++i) {
    if (done_[i]) continue;
    results[i] = envs_[i]->Step(actions[i]);
    done_[i] = results[i].terminated || results[i].truncated;
  }
  return results;
}

bool VectorEnv::all_done() const { return std::all_of(done_.begin(), done_.end(), [](bool d) { return d; }); }

}  // namespace rsd::envs
