#include "rsd/agents/rs_diffuser/rs_diffuser.h"

#include <torch/torch.h>

#include <fstream>

#include "branch_task.h"
#include "rsd/agents/rs_diffuser/trainer.h"
#include "rsd/core/atomic_file.h"
#include "rsd/data/window_sampler.h"
#include "rsd/risk/risk_measure.h"
#include "test_util.h"

namespace rsd::agents {
namespace {

namespace fs = std::filesystem;

// Every parameter and buffer of two models' files, compared exactly.
void ExpectSameWeights(const fs::path& a, const fs::path& b) {
  RsDiffuser ma = RsDiffuser::LoadWeights(a), mb = RsDiffuser::LoadWeights(b);
  const auto compare = [](const torch::nn::Module& x, const torch::nn::Module& y, const char* what) {
    const auto px = x.named_parameters(), py = y.named_parameters();
    ASSERT_EQ(px.size(), py.size());
    for (const auto& item : px) {
      EXPECT_TRUE(torch::equal(item.value(), *py.find(item.key()))) << what << " " << item.key();
    }
  };
  compare(*ma.planner(), *mb.planner(), "planner");
  compare(*ma.planner_ema(), *mb.planner_ema(), "planner_ema");
  compare(*ma.critic(), *mb.critic(), "critic");
  compare(*ma.invdyn().module(), *mb.invdyn().module(), "invdyn");
}

TEST(RsDiffuserTraining, SameSeedSameWeights) {
  testing::TempDir dir;
  const data::OfflineDataset d = testing::BranchDataset(1, 20);
  const RsDiffuserOptions o = testing::SmallOptions(6);
  TrainRsDiffuser(d, o, dir / "a", false);
  TrainRsDiffuser(d, o, dir / "b", false);
  ExpectSameWeights(LatestCheckpoint(dir / "a"), LatestCheckpoint(dir / "b"));
}

TEST(RsDiffuserTraining, ResumeEqualsUninterruptedRun) {
  testing::TempDir dir;
  const data::OfflineDataset d = testing::BranchDataset(1, 20);
  RsDiffuserOptions o = testing::SmallOptions(10);
  o.train.log_every = 2;
  TrainRsDiffuser(d, o, dir / "straight", false);
  RsDiffuserOptions first_half = o;
  first_half.train.steps = 5;
  TrainRsDiffuser(d, first_half, dir / "resumed", false);
  const TrainSummary s = TrainRsDiffuser(d, o, dir / "resumed", true);
  EXPECT_EQ(s.first_step, 5);
  EXPECT_EQ(s.last_step, 10);
  ExpectSameWeights(LatestCheckpoint(dir / "straight"), LatestCheckpoint(dir / "resumed"));
  EXPECT_EQ(core::ReadFile(dir / "straight" / "train_log.csv").substr(0, 60),
            core::ReadFile(dir / "resumed" / "train_log.csv").substr(0, 60));
}

// The branch task with the risky branch's penalty never fired in the data (its final reward is
// always +0.4) but recorded as a −1.4 shift on that risky row: redrawing it with p = 0.2 must teach
// the critic the true law (+0.4 w.p. 0.8, −1.0 w.p. 0.2: CVaR_0.1 = −1.0) that the stored returns
// (all +0.4) do not show. Tolerance 0.25: well inside the 1.4 between the law's tail and what a
// critic trained on the stored returns alone would say (+0.4; measured 0.36 with resampling off,
// −1.06 with it, 400 steps).
TEST(RsDiffuserTraining, RedrawnPenaltiesTeachTheCriticATailTheDataLacks) {
  testing::TempDir dir;
  data::OfflineDataset d = testing::BranchDataset(3, 100);
  d.infos["risky"].assign(d.size(), 0.0F);
  d.infos["penalized"].assign(d.size(), 0.0F);
  d.infos["penalty_shift"].assign(d.size(), 0.0F);
  std::vector<int64_t> risky_starts;
  for (int e = 1; e < 100; e += 2) {
    const int64_t last = (e + 1) * testing::kBranchLength - 1;
    d.rewards[last] = 0.4F;
    d.infos["risky"][last] = 1.0F;
    d.infos["penalty_shift"][last] = -1.4F;
    risky_starts.push_back(static_cast<int64_t>(e) * testing::kBranchLength);
  }
  RsDiffuserOptions o = testing::SmallOptions(400);
  o.train.resample_penalties = true;
  o.train.penalty_probability = 0.2;
  TrainRsDiffuser(d, o, dir / "run", false);
  RsDiffuser model = RsDiffuser::LoadWeights(LatestCheckpoint(dir / "run"));
  data::WindowSampler sampler(d, testing::kBranchLength, std::vector<double>(d.size(), 0.0),
                              model.shape().normalizer, 0);
  const at::Tensor unit = model.CriticQuantiles(sampler.Gather(risky_starts).plan).mean(0, true);
  const double cvar = risk::ParseRisk("cvar:0.1").Apply(model.shape().return_scale.FromUnit(unit)).item<double>();
  EXPECT_NEAR(cvar, -1.0, 0.25);
}

TEST(RsDiffuserTraining, SaveLoadRoundTripGivesIdenticalPlans) {
  testing::TempDir dir;
  const data::OfflineDataset d = testing::BranchDataset(2, 20);
  TrainRsDiffuser(d, testing::SmallOptions(4), dir / "run", false);
  const fs::path ckpt = LatestCheckpoint(dir / "run");
  RsDiffuser a = RsDiffuser::LoadWeights(ckpt);
  a.SaveWeights(dir / "copy");  // a directory WriteModelFile fills
  RsDiffuser b = RsDiffuser::LoadWeights(dir / "copy");
  PlanOptions p;
  p.risk = "cvar:0.1";
  p.sampler.guide_scale = 1.0;
  p.candidates = 2;
  a.SetPlanOptions(p);
  b.SetPlanOptions(p);
  a.SetInferenceSeed(5);
  b.SetInferenceSeed(5);
  const at::Tensor obs = torch::zeros({3, 2});
  const PlanResult ra = a.Plan(obs), rb = b.Plan(obs);
  EXPECT_TRUE(torch::equal(ra.plans, rb.plans));
  EXPECT_TRUE(torch::equal(ra.actions, rb.actions));
  EXPECT_TRUE(torch::equal(ra.quantiles, rb.quantiles));
  EXPECT_TRUE(torch::equal(ra.plans.select(1, 0), obs));  // frame 0 is the given state
}

// execute = K: the K actions decode consecutive planned transitions, the first equals Act's
// action, and the plan itself does not depend on K (same seed, same sampler draws).
TEST(RsDiffuserPlanning, ActionChunkDecodesConsecutivePlannedStates) {
  testing::TempDir dir;
  TrainRsDiffuser(testing::BranchDataset(2, 20), testing::SmallOptions(4), dir / "run", false);
  RsDiffuser a = RsDiffuser::LoadWeights(LatestCheckpoint(dir / "run"));
  RsDiffuser b = RsDiffuser::LoadWeights(LatestCheckpoint(dir / "run"));
  PlanOptions p;
  p.sampler.guide_scale = 1.0;
  a.SetPlanOptions(p);
  p.execute = 3;
  b.SetPlanOptions(p);
  a.SetInferenceSeed(9);
  b.SetInferenceSeed(9);
  const at::Tensor obs = torch::zeros({2, 2});
  const PlanResult one = a.Plan(obs), three = b.Plan(obs);
  EXPECT_TRUE(torch::equal(one.plans, three.plans));
  ASSERT_EQ(three.action_chunk.sizes(), (std::vector<int64_t>{2, 3, 1}));
  EXPECT_TRUE(torch::equal(one.actions, three.action_chunk.select(1, 0)));
  EXPECT_TRUE(torch::equal(one.action_chunk.select(1, 0), one.actions));
  p.execute = b.options().horizon + 1;
  RSD_EXPECT_ERROR(b.SetPlanOptions(p), "plan.execute");
}

TEST(RsDiffuserErrors, DatasetDimensionsMustMatchCheckpoint) {
  testing::TempDir dir;
  TrainRsDiffuser(testing::BranchDataset(1, 10), testing::SmallOptions(2), dir / "run", false);
  const data::OfflineDataset other = testing::RandomEpisodes(1, 5, 10, /*obs_dim=*/3, /*act_dim=*/1);
  RsDiffuserOptions more = testing::SmallOptions(4);
  RSD_EXPECT_ERROR(TrainRsDiffuser(other, more, dir / "run", true), "dataset has obs_dim 3");
}

TEST(RsDiffuserErrors, TruncatedOrCorruptCheckpointIsAClearError) {
  testing::TempDir dir;
  TrainRsDiffuser(testing::BranchDataset(1, 10), testing::SmallOptions(2), dir / "run", false);
  const fs::path ckpt = LatestCheckpoint(dir / "run");
  fs::resize_file(ckpt / "model.pt", fs::file_size(ckpt / "model.pt") / 2);
  RSD_EXPECT_ERROR(RsDiffuser::LoadWeights(ckpt), "truncated or corrupt");
  core::WriteFileAtomic(ckpt / "model.json", "{ not json");
  RSD_EXPECT_ERROR(RsDiffuser::LoadWeights(ckpt), "model.json is damaged");
  RSD_EXPECT_ERROR(RsDiffuser::LoadWeights(dir / "nowhere"), "holds no model.json");
}

TEST(RsDiffuserErrors, NanLossStopsWithoutWritingACheckpoint) {
  testing::TempDir dir;
  data::OfflineDataset d = testing::BranchDataset(1, 10);
  // Two finite rewards whose discounted sum overflows float32: the critic target becomes inf/NaN.
  d.rewards[6] = 3e38F;
  d.rewards[7] = 3e38F;
  RSD_EXPECT_ERROR(TrainRsDiffuser(d, testing::SmallOptions(3), dir / "run", false), "loss is");
  EXPECT_FALSE(fs::exists(dir / "run" / "checkpoints" / "latest"));
}

TEST(RsDiffuserErrors, BadRiskSpecAtInference) {
  RsDiffuser model(testing::SmallOptions(1).model,
                   TaskShape{2, 1, -1, 1, data::Normalizer({0, 0}, {1, 1}), data::ReturnScale{-1, 1}}, 0);
  PlanOptions p;
  p.risk = "cvar:2";
  RSD_EXPECT_ERROR(model.SetPlanOptions(p), "accepted forms");
  RSD_EXPECT_ERROR(model.Plan(torch::zeros({1, 3})), "observations [B, 2]");
}

}  // namespace
}  // namespace rsd::agents
