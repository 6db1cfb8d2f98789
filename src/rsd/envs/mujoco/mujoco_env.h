// MujocoEnv: what the MuJoCo robots share — a shared read-only mjModel, this copy's mjData and
// random stream, the frame-skipped physics step, divergence detection and full-state access.
//
// Divergence: when MuJoCo meets a bad number in qpos, qvel or qacc it resets the data and warns;
// Simulate() notices that warning and returns false, so the environment ends the episode with a
// logged warning instead of handing NaN or a silently teleported robot to the agent.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <string>
#include <vector>

#include "rsd/core/rng.h"
#include "rsd/envs/env.h"

namespace rsd::envs {

class MujocoEnv : public Env {
 public:
  ~MujocoEnv() override;
  MujocoEnv(const MujocoEnv&) = delete;
  MujocoEnv& operator=(const MujocoEnv&) = delete;

  const EnvSpec& spec() const override { return spec_; }
  // The full simulator state: nq qpos values then nv qvel values (`rsd env replay --init`).
  void SetState(const std::vector<double>& state) override;
  std::vector<double> FullState() const;

  const mjModel& model() const { return *model_; }
  const mjData& data() const { return *data_; }
  double dt() const { return model_->opt.timestep * frame_skip_; }
  int frame_skip() const { return frame_skip_; }

 protected:
  MujocoEnv(std::shared_ptr<const mjModel> model, int frame_skip, EnvSpec spec);

  // Clips `action` to the motors' control range (the action bounds of spec()).
  std::vector<double> ClipAction(const std::vector<double>& action) const;
  // frame_skip physics steps with ctrl = action; false if the simulation diverged.
  bool Simulate(const std::vector<double>& ctrl);
  // Sets qpos and qvel and recomputes the derived quantities (mj_forward).
  void SetQposQvel(const std::vector<double>& qpos, const std::vector<double>& qvel);
  std::vector<double> Qpos() const;
  std::vector<double> Qvel() const;
  // The model's reference pose (qpos0), the centre of every reset distribution.
  std::vector<double> InitialQpos() const;
  // The step result when Simulate() failed: logs a warning and ends the episode as diverged and
  // truncated (not terminal: the simulator, not the robot, failed), with the current observation.
  StepResult DivergedStep(std::vector<double> obs) const;

  EnvSpec spec_;
  core::Rng rng_{0};
  int steps_ = 0;

 private:
  int WarningCount() const;
  std::shared_ptr<const mjModel> model_;
  mjData* data_ = nullptr;
  int frame_skip_ = 1;
};

// Adds U(−scale, scale) to each value (gym's uniform reset noise).
void AddUniformNoise(std::vector<double>& values, double scale, core::Rng& rng);
// Adds scale·N(0, 1) to each value (gym's Gaussian velocity noise).
void AddNormalNoise(std::vector<double>& values, double scale, core::Rng& rng);

}  // namespace rsd::envs
