// The MuJoCo robots against BENCHMARKS.md's definitions: dimensions, reset distributions, reward
// terms recomputed by hand from the simulator state, healthy-termination boundaries, penalty
// frequencies, determinism and the model-loading errors a user can hit.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "rsd/core/error.h"
#include "rsd/envs/mujoco/ant_obstacle.h"
#include "rsd/envs/mujoco/embedded_models.h"
#include "rsd/envs/mujoco/risky_locomotion.h"
#include "rsd/envs/vector_env.h"
#include "temp_dir.h"

namespace rsd::envs {
namespace {

std::unique_ptr<Env> Make(const std::string& name, const std::vector<std::string>& sets = {}) {
  core::Config config;
  config.Override(sets);
  return MakeEnv(name, config);
}

std::vector<double> ConstantAction(const Env& env, double value) {
  return std::vector<double>(env.spec().act_dim, value);
}

TEST(MujocoEnvs, ObservationAndActionDimensions) {
  struct Expected {
    const char* name;
    int obs, act;
    double high;
  };
  for (const Expected& e : {Expected{"risky-halfcheetah", 17, 6, 1.0}, Expected{"risky-hopper", 11, 3, 1.0},
                            Expected{"risky-walker2d", 17, 6, 1.0}, Expected{"risky-ant", 113, 8, 30.0}}) {
    std::unique_ptr<Env> env = Make(e.name);
    EXPECT_EQ(env->spec().obs_dim, e.obs) << e.name;
    EXPECT_EQ(env->spec().act_dim, e.act) << e.name;
    EXPECT_DOUBLE_EQ(env->spec().act_high, e.high) << e.name;
    EXPECT_DOUBLE_EQ(env->spec().act_low, -e.high) << e.name;
    EXPECT_EQ(static_cast<int>(env->Reset(3).size()), e.obs) << e.name;
    EXPECT_EQ(static_cast<int>(env->Step(ConstantAction(*env, 0.3)).obs.size()), e.obs) << e.name;
  }
  EXPECT_EQ(Make("risky-hopper")->spec().max_steps, 500);  // the paper's episode cap
  EXPECT_EQ(Make("risky-ant")->spec().max_steps, 200);
  EXPECT_EQ(Make("risky-hopper", {"env.max_steps=200"})->spec().max_steps, 200);
}

// Reset: qpos0 + U(±q) and qvel + U(±v) (or v·N(0,1)); checked over many seeds against the bounds
// and, for the Gaussian, the sample standard deviation within 5 standard errors.
TEST(MujocoEnvs, ResetNoiseRanges) {
  struct Case {
    const char* name;
    double qpos_noise, qvel_noise;
    bool gaussian;
  };
  for (const Case& c : {Case{"risky-halfcheetah", 0.1, 0.1, true}, Case{"risky-hopper", 5e-3, 5e-3, false},
                        Case{"risky-walker2d", 5e-3, 5e-3, false}}) {
    std::unique_ptr<Env> env = Make(c.name);
    auto& mj = dynamic_cast<MujocoEnv&>(*env);
    const mjModel& m = mj.model();
    double max_qpos = 0, max_qvel = 0, sum_sq = 0;
    int count = 0;
    for (uint64_t seed = 0; seed < 300; ++seed) {
      env->Reset(seed);
      const std::vector<double> state = mj.FullState();
      for (int i = 0; i < m.nq; ++i) max_qpos = std::max(max_qpos, std::abs(state[i] - m.qpos0[i]));
      for (int i = 0; i < m.nv; ++i) {
        max_qvel = std::max(max_qvel, std::abs(state[m.nq + i]));
        sum_sq += state[m.nq + i] * state[m.nq + i];
        ++count;
      }
    }
    EXPECT_LE(max_qpos, c.qpos_noise) << c.name;
    EXPECT_GT(max_qpos, 0.95 * c.qpos_noise) << c.name;  // 300 × nq draws reach the edge
    if (c.gaussian) {
      // E[v²] = σ²; the sample mean of v² has standard error σ²·√(2/n).
      const double variance = sum_sq / count, sigma2 = c.qvel_noise * c.qvel_noise;
      EXPECT_NEAR(variance, sigma2, 5 * sigma2 * std::sqrt(2.0 / count)) << c.name;
    } else {
      EXPECT_LE(max_qvel, c.qvel_noise) << c.name;
      EXPECT_GT(max_qvel, 0.95 * c.qvel_noise) << c.name;
    }
  }
}

TEST(MujocoEnvs, AntResetsOutsideTheDiskInTheSpawnBox) {
  RiskyAnt ant;
  for (uint64_t seed = 0; seed < 300; ++seed) {
    const std::vector<double> obs = ant.Reset(seed);
    EXPECT_GE(obs[0], 0.0);
    EXPECT_LE(obs[0], 7.0);
    EXPECT_GE(obs[1], 0.0);
    EXPECT_LE(obs[1], 7.0);
    EXPECT_FALSE(ant.InDisk(obs[0], obs[1])) << seed;
    EXPECT_NEAR(obs[2], 0.75, 0.1 + 1e-12) << seed;  // torso height qpos0 ± 0.1
    for (int i = 29; i < 113; ++i) EXPECT_EQ(obs[i], 0.0);  // cfrc_ext: zeros, as documented
  }
}

// Reward terms from qpos before/after the step: Δx/dt + healthy − w‖a‖², penalties off.
TEST(MujocoEnvs, LocomotionRewardMatchesHandComputation) {
  struct Case {
    const char* name;
    double healthy, ctrl_weight, dt;
  };
  for (const Case& c : {Case{"risky-halfcheetah", 0, 0.1, 0.05}, Case{"risky-hopper", 1, 1e-3, 0.008},
                        Case{"risky-walker2d", 1, 1e-3, 0.008}}) {
    std::unique_ptr<Env> env = Make(c.name, {"env.penalty_probability=0"});
    auto& mj = dynamic_cast<MujocoEnv&>(*env);
    EXPECT_DOUBLE_EQ(mj.dt(), c.dt) << c.name;
    env->Reset(11);
    core::Rng rng(5);
    for (int t = 0; t < 5; ++t) {
      std::vector<double> a(env->spec().act_dim);
      for (double& v : a) v = rng.Uniform(-1.5, 1.5);  // some beyond the bounds: clipped
      const double x_before = mj.FullState()[0];
      const StepResult r = env->Step(a);
      const std::vector<double> state = mj.FullState();
      double ctrl = 0;
      for (double v : a) ctrl += std::pow(std::clamp(v, -1.0, 1.0), 2);
      const double expected = (state[0] - x_before) / c.dt + c.healthy - c.ctrl_weight * ctrl;
      EXPECT_NEAR(r.reward, expected, 1e-9) << c.name << " step " << t;
      // Observation: qpos without x, then qvel (clipped to ±10 for hopper and walker).
      const int nq = mj.model().nq;
      for (int i = 1; i < nq; ++i) EXPECT_DOUBLE_EQ(r.obs[i - 1], state[i]);
      EXPECT_DOUBLE_EQ(r.obs[nq - 1], c.healthy > 0 ? std::clamp(state[nq], -10.0, 10.0) : state[nq]);
      if (r.terminated) break;
    }
  }
}

TEST(MujocoEnvs, AntRewardMatchesHandComputation) {
  RiskyAnt ant(AntObstacleOptions{});
  ant.Reset(2);
  std::vector<double> a(8);
  core::Rng rng(1);
  for (int t = 0; t < 5; ++t) {
    for (double& v : a) v = rng.Uniform(-30, 30);
    const double x0 = ant.FullState()[0], y0 = ant.FullState()[1];
    const StepResult r = ant.Step(a);
    const double x = ant.FullState()[0], y = ant.FullState()[1];
    const double expected = -std::hypot(10 - x, 10 - y) + 0.1 * std::hypot(x - x0, y - y0) / 0.1 +
                            (r.penalized ? -90.0 : 0.0);
    EXPECT_NEAR(r.reward, expected, 1e-9) << t;
    EXPECT_EQ(r.risky, ant.InDisk(x, y));
  }
}

TEST(MujocoEnvs, AntGoalTerminatesWithBonus) {
  RiskyAnt ant;
  ant.Reset(0);
  std::vector<double> state = ant.FullState();
  state[0] = 9.6;
  state[1] = 9.7;
  ant.SetState(state);
  const StepResult r = ant.Step(std::vector<double>(8, 0.0));
  const double x = ant.FullState()[0], y = ant.FullState()[1];
  ASSERT_LT(std::hypot(10 - x, 10 - y), 1.0);
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_NEAR(r.reward, -std::hypot(10 - x, 10 - y) + std::hypot(x - 9.6, y - 9.7) + 1.0, 1e-9);
}

// gym v3's healthy ranges are open intervals; probe a hair either side of each edge.
TEST(MujocoEnvs, HealthyTerminationBoundaries) {
  auto probe = [](const char* name, int index, double value) {
    std::unique_ptr<Env> env = Make(name);
    auto& robot = dynamic_cast<RiskyLocomotion&>(*env);
    env->Reset(0);
    std::vector<double> state = robot.FullState();
    state[index] = value;
    robot.SetState(state);
    return robot.IsHealthy();
  };
  EXPECT_TRUE(probe("risky-hopper", 1, 0.7 + 1e-9));
  EXPECT_FALSE(probe("risky-hopper", 1, 0.7));
  EXPECT_TRUE(probe("risky-hopper", 2, 0.2 - 1e-9));
  EXPECT_FALSE(probe("risky-hopper", 2, 0.2));
  EXPECT_FALSE(probe("risky-hopper", 2, -0.2));
  EXPECT_TRUE(probe("risky-hopper", 8, 99.0));    // qvel of the rootz slide
  EXPECT_FALSE(probe("risky-hopper", 8, 100.0));  // any state entry beyond 100
  EXPECT_TRUE(probe("risky-walker2d", 1, 0.8 + 1e-9));
  EXPECT_FALSE(probe("risky-walker2d", 1, 0.8));
  EXPECT_TRUE(probe("risky-walker2d", 1, 2.0 - 1e-9));
  EXPECT_FALSE(probe("risky-walker2d", 1, 2.0));
  EXPECT_TRUE(probe("risky-walker2d", 2, -1.0 + 1e-9));
  EXPECT_FALSE(probe("risky-walker2d", 2, 1.0));
  EXPECT_TRUE(probe("risky-halfcheetah", 1, -5.0));  // the cheetah never terminates
}

TEST(MujocoEnvs, FallingHopperTerminates) {
  std::unique_ptr<Env> env = Make("risky-hopper");
  env->Reset(0);
  bool terminated = false;
  for (int t = 0; t < 500 && !terminated; ++t) terminated = env->Step({1.0, -1.0, 1.0}).terminated;
  EXPECT_TRUE(terminated);
}

// Penalty frequency among risky steps: binomial(n, p), accepted within 4 standard deviations.
TEST(MujocoEnvs, PenaltyFrequencyIsBinomial) {
  struct Case {
    const char* name;
    double p;
    std::vector<std::string> sets;
  };
  // A tiny threshold makes almost every step risky, so the sample is large.
  for (const Case& c : {Case{"risky-hopper", 0.1, {"env.risk_threshold=1e-6"}},
                        Case{"risky-walker2d", 0.1, {"env.risk_threshold=1e-6"}},
                        Case{"risky-halfcheetah", 0.05, {"env.risk_threshold=1e-6"}}}) {
    std::unique_ptr<Env> env = Make(c.name, c.sets);
    int risky = 0, penalized = 0;
    core::Rng rng(9);
    for (uint64_t episode = 0; episode < 40; ++episode) {
      env->Reset(episode);
      for (int t = 0; t < 100; ++t) {
        std::vector<double> a(env->spec().act_dim);
        for (double& v : a) v = rng.Uniform(-1, 1);
        const StepResult r = env->Step(a);
        risky += r.risky;
        penalized += r.penalized;
        EXPECT_TRUE(r.risky || !r.penalized);
        if (r.terminated || r.truncated) break;
      }
    }
    ASSERT_GT(risky, 500) << c.name;
    const double sd = std::sqrt(risky * c.p * (1 - c.p));
    EXPECT_NEAR(penalized, risky * c.p, 4 * sd) << c.name << ": " << penalized << " of " << risky;
  }
}

TEST(MujocoEnvs, CheetahPenaltyReplacesTheForwardTerm) {
  std::unique_ptr<Env> env = Make("risky-halfcheetah", {"env.risk_threshold=1e-9", "env.penalty_probability=1"});
  env->Reset(4);
  const std::vector<double> a = {0.5, -0.5, 0.5, 0.5, -0.5, 0.5};
  for (int t = 0; t < 20; ++t) {
    const StepResult r = env->Step(a);
    if (r.risky) {
      EXPECT_TRUE(r.penalized);
      EXPECT_NEAR(r.reward, -70.0 - 0.1 * 6 * 0.25, 1e-12);
    }
  }
  // With the penalty off, a risky step still records the shift that firing would make: reward +
  // shift is the penalized reward (what a critic redrawing penalties relies on).
  std::unique_ptr<Env> off = Make("risky-halfcheetah", {"env.risk_threshold=1e-9", "env.penalty_probability=0"});
  off->Reset(4);
  int risky = 0;
  for (int t = 0; t < 20; ++t) {
    const StepResult r = off->Step(a);
    EXPECT_FALSE(r.penalized);
    if (!r.risky) {
      EXPECT_EQ(r.penalty_shift, 0.0);
      continue;
    }
    ++risky;
    EXPECT_NEAR(r.reward + r.penalty_shift, -70.0 - 0.1 * 6 * 0.25, 1e-9);
  }
  EXPECT_GT(risky, 0);
}

TEST(MujocoEnvs, HopperPitchRiskUsesThePitchAfterTheStep) {
  std::unique_ptr<Env> env = Make("risky-hopper", {"env.penalty_probability=0"});
  auto& robot = dynamic_cast<RiskyLocomotion&>(*env);
  env->Reset(0);
  for (int t = 0; t < 30; ++t) {
    const StepResult r = env->Step({0.3, -0.2, 0.1});
    EXPECT_EQ(r.risky, std::abs(robot.FullState()[2]) >= 0.1) << t;
    if (r.terminated) break;
  }
}

TEST(MujocoEnvs, ReplayIsDeterministicAndThreadCountFree) {
  for (const char* name : {"risky-halfcheetah", "risky-hopper", "risky-walker2d", "risky-ant"}) {
    auto run = [&](int threads) {
      core::Config config;
      config.Override(fmt::format("env.threads={}", threads));
      VectorEnv envs(name, config, 6);
      EXPECT_EQ(envs.threads(), threads);
      std::vector<std::vector<double>> trace = envs.Reset(77);
      core::Rng rng(3);
      for (int t = 0; t < 15; ++t) {
        std::vector<std::vector<double>> actions(6, std::vector<double>(envs.spec().act_dim));
        for (auto& a : actions) {
          for (double& v : a) v = rng.Uniform(envs.spec().act_low, envs.spec().act_high);
        }
        for (const StepResult& r : envs.Step(actions)) {
          trace.push_back(r.obs);
          trace.push_back({r.reward, double(r.penalized)});
        }
      }
      return trace;
    };
    EXPECT_EQ(run(1), run(2)) << name;  // bit-identical, whatever the thread count
  }
}

TEST(MujocoEnvs, DivergingSimulationEndsTheEpisode) {
  std::unique_ptr<Env> env = Make("risky-hopper");
  auto& robot = dynamic_cast<MujocoEnv&>(*env);
  env->Reset(0);
  std::vector<double> state = robot.FullState();
  state[6 + 3] = 1e12;  // beyond MuJoCo's velocity sanity limit
  robot.SetState(state);
  const StepResult r = env->Step({0, 0, 0});
  EXPECT_TRUE(r.diverged);
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
  for (double v : r.obs) EXPECT_TRUE(std::isfinite(v));
}

TEST(MujocoEnvs, SetStateNamesTheExpectedLayout) {
  std::unique_ptr<Env> env = Make("risky-hopper");
  try {
    env->SetState({1, 2, 3});
    FAIL() << "a 3-value state was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("qpos (6 values) followed by qvel (6 values)"));
  }
}

TEST(MujocoEnvs, EveryRobotShipsItsModel) {
  std::vector<std::string> names;
  for (const EmbeddedModel& m : EmbeddedModels()) names.emplace_back(m.file_name);
  for (const char* file : {"half_cheetah.xml", "hopper.xml", "walker2d.xml", "ant_obstacle.xml"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), file), names.end()) << file;
  }
}

TEST(MujocoEnvs, MalformedModelXmlGivesMujocosMessageAndTheFileName) {
  testing::TempDir dir;
  const std::string path = (dir / "broken.xml").string();
  std::ofstream(path) << "<mujoco>\n  <worldbody>\n    <body><geom type=\"capsule\"\n</mujoco>\n";
  try {
    Make("risky-hopper", {"env.model_xml=" + path});
    FAIL() << "a malformed model loaded";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_THAT(message, ::testing::HasSubstr(path));
    EXPECT_THAT(message, ::testing::HasSubstr("XML"));  // MuJoCo's parser message
  }
  try {
    Make("risky-hopper", {"env.model_xml=" + (dir / "missing.xml").string()});
    FAIL() << "a missing model loaded";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("does not exist"));
  }
}

TEST(MujocoEnvs, ModelXmlWithOtherJointsIsRejected) {
  testing::TempDir dir;
  const std::string path = (dir / "pendulum.xml").string();
  std::ofstream(path) << "<mujoco><worldbody><body><joint name=\"j\" type=\"hinge\"/><geom size=\"0.1\"/>"
                         "</body></worldbody><actuator><motor joint=\"j\"/></actuator></mujoco>";
  try {
    Make("risky-hopper", {"env.model_xml=" + path});
    FAIL() << "a model with the wrong joints loaded";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("nq=1, nv=1, nu=1, but risky-hopper needs nq=6"));
  }
}

TEST(MujocoEnvs, UserModelWithTheSameLayoutIsUsed) {
  // A user variant: the shipped hopper with twice the foot friction loads and steps.
  std::string xml;
  for (const EmbeddedModel& m : EmbeddedModels()) {
    if (m.file_name == "hopper.xml") xml = std::string(m.xml);
  }
  const std::string from = "friction=\"2.0 0.1 0.1\"";
  ASSERT_NE(xml.find(from), std::string::npos);
  xml.replace(xml.find(from), from.size(), "friction=\"4.0 0.1 0.1\"");
  testing::TempDir dir;
  const std::string path = (dir / "my_hopper.xml").string();
  std::ofstream(path) << xml;
  std::unique_ptr<Env> env = Make("risky-hopper", {"env.model_xml=" + path});
  const mjModel& m = dynamic_cast<MujocoEnv&>(*env).model();
  EXPECT_DOUBLE_EQ(m.geom_friction[3 * (m.ngeom - 1)], 4.0);  // the foot is the last geom
  env->Reset(0);
  EXPECT_EQ(env->Step({0, 0, 0}).obs.size(), 11u);
}

}  // namespace
}  // namespace rsd::envs
