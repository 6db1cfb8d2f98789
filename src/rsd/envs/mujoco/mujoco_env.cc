#include "rsd/envs/mujoco/mujoco_env.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "rsd/core/error.h"

namespace rsd::envs {

MujocoEnv::MujocoEnv(std::shared_ptr<const mjModel> model, int frame_skip, EnvSpec spec)
    : spec_(std::move(spec)), model_(std::move(model)), frame_skip_(frame_skip) {
  RSD_CHECK(frame_skip_ >= 1, "frame skip must be at least 1, got {}", frame_skip_);
  data_ = mj_makeData(model_.get());
  RSD_CHECK(data_ != nullptr, "MuJoCo could not allocate simulation data for {}", spec_.name);
  mj_forward(model_.get(), data_);
}

MujocoEnv::~MujocoEnv() { mj_deleteData(data_); }

std::vector<double> MujocoEnv::ClipAction(const std::vector<double>& action) const {
  RSD_CHECK(static_cast<int>(action.size()) == spec_.act_dim, "{} takes {} action values, got {}",
            spec_.name, spec_.act_dim, action.size());
  std::vector<double> clipped(action.size());
  for (size_t i = 0; i < action.size(); ++i) {
    RSD_CHECK(std::isfinite(action[i]), "{}: action {} is {}; actions must be finite numbers",
              spec_.name, i, action[i]);
    clipped[i] = std::clamp(action[i], spec_.act_low, spec_.act_high);
  }
  return clipped;
}

int MujocoEnv::WarningCount() const {
  return data_->warning[mjWARN_BADQPOS].number + data_->warning[mjWARN_BADQVEL].number +
         data_->warning[mjWARN_BADQACC].number;
}

bool MujocoEnv::Simulate(const std::vector<double>& ctrl) {
  std::copy(ctrl.begin(), ctrl.end(), data_->ctrl);
  const int before = WarningCount();
  for (int k = 0; k < frame_skip_; ++k) {
    mj_step(model_.get(), data_);
    if (WarningCount() != before) return false;
  }
  return true;
}

StepResult MujocoEnv::DivergedStep(std::vector<double> obs) const {
  spdlog::warn("{}: the simulation diverged at step {} (MuJoCo reported a bad qpos/qvel/qacc); the "
               "episode ends here",
               spec_.name, steps_);
  StepResult r;
  r.obs = std::move(obs);
  r.truncated = true;
  r.diverged = true;
  return r;
}

void MujocoEnv::SetQposQvel(const std::vector<double>& qpos, const std::vector<double>& qvel) {
  std::copy(qpos.begin(), qpos.end(), data_->qpos);
  std::copy(qvel.begin(), qvel.end(), data_->qvel);
  mj_forward(model_.get(), data_);
}

std::vector<double> MujocoEnv::Qpos() const { return {data_->qpos, data_->qpos + model_->nq}; }
std::vector<double> MujocoEnv::Qvel() const { return {data_->qvel, data_->qvel + model_->nv}; }
std::vector<double> MujocoEnv::InitialQpos() const { return {model_->qpos0, model_->qpos0 + model_->nq}; }

std::vector<double> MujocoEnv::FullState() const {
  std::vector<double> state = Qpos();
  const std::vector<double> qvel = Qvel();
  state.insert(state.end(), qvel.begin(), qvel.end());
  return state;
}

void MujocoEnv::SetState(const std::vector<double>& state) {
  const int nq = model_->nq, nv = model_->nv;
  RSD_CHECK(static_cast<int>(state.size()) == nq + nv,
            "{} state is qpos ({} values) followed by qvel ({} values), {} in all; got {}", spec_.name,
            nq, nv, nq + nv, state.size());
  for (size_t i = 0; i < state.size(); ++i) {
    RSD_CHECK(std::isfinite(state[i]), "{} state value {} is {}", spec_.name, i, state[i]);
  }
  mj_resetData(model_.get(), data_);
  SetQposQvel({state.begin(), state.begin() + nq}, {state.begin() + nq, state.end()});
}

void AddUniformNoise(std::vector<double>& values, double scale, core::Rng& rng) {
  for (double& v : values) v += rng.Uniform(-scale, scale);
}

void AddNormalNoise(std::vector<double>& values, double scale, core::Rng& rng) {
  for (double& v : values) v += scale * rng.Normal();
}

}  // namespace rsd::envs
