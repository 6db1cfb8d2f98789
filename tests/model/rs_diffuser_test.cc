#include "rsd/agents/rs_diffuser/rs_diffuser.h"

#include <torch/torch.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "branch_task.h"
#include "rsd/agents/rs_diffuser/trainer.h"
#include "rsd/core/atomic_file.h"
#include "rsd/core/config.h"
#include "rsd/data/window_sampler.h"
#include "rsd/risk/risk_measure.h"
#include "test_util.h"

namespace rsd::agents {
namespace {

namespace fs = std::filesystem;

// Whether two modules of the same architecture hold exactly the same parameters.
bool SameParameters(const torch::nn::Module& x, const torch::nn::Module& y) {
  const auto px = x.named_parameters(), py = y.named_parameters();
  if (px.size() != py.size()) return false;
  for (const auto& item : px) {
    const at::Tensor* other = py.find(item.key());
    if (other == nullptr || !torch::equal(item.value(), *other)) return false;
  }
  return true;
}

// The same plan options and inference seed for every model, so their plans can be compared.
void PrepareToPlan(std::initializer_list<RsDiffuser*> models, const PlanOptions& options, uint64_t seed) {
  for (RsDiffuser* m : models) {
    m->SetPlanOptions(options);
    m->SetInferenceSeed(seed);
  }
}

// Every parameter and buffer of two models' files, compared exactly.
void ExpectSameWeights(const fs::path& a, const fs::path& b) {
  RsDiffuser ma = RsDiffuser::LoadWeights(a), mb = RsDiffuser::LoadWeights(b);
  const auto compare = [](const torch::nn::Module& x, const torch::nn::Module& y, const char* what) {
    EXPECT_TRUE(SameParameters(x, y)) << what;
  };
  compare(*ma.planner(), *mb.planner(), "planner");
  compare(*ma.planner_ema(), *mb.planner_ema(), "planner_ema");
  compare(*ma.critic(), *mb.critic(), "critic");
  compare(*ma.invdyn().module(), *mb.invdyn().module(), "invdyn");
  ASSERT_EQ(static_cast<bool>(ma.ranking_critic()), static_cast<bool>(mb.ranking_critic()));
  if (ma.ranking_critic()) compare(*ma.ranking_critic(), *mb.ranking_critic(), "ranking_critic");
}

TEST(RsDiffuserTraining, SameSeedSameWeights) {
  testing::TempDir dir;
  const data::OfflineDataset d = testing::BranchDataset(1, 20);
  const RsDiffuserOptions o = testing::SmallOptions(6);
  TrainRsDiffuser(d, o, dir / "a", false);
  TrainRsDiffuser(d, o, dir / "b", false);
  ExpectSameWeights(LatestCheckpoint(dir / "a"), LatestCheckpoint(dir / "b"));
}

// Also with a ranking critic, whose optimizer state is part of the checkpoint.
TEST(RsDiffuserTraining, ResumeEqualsUninterruptedRun) {
  testing::TempDir dir;
  const data::OfflineDataset d = testing::BranchDataset(1, 20);
  RsDiffuserOptions o = testing::SmallOptions(10);
  o.train.log_every = 2;
  o.model.ranking_critic = "clean";
  TrainRsDiffuser(d, o, dir / "straight", false);
  RsDiffuserOptions first_half = o;
  first_half.train.steps = 5;
  TrainRsDiffuser(d, first_half, dir / "resumed", false);
  const TrainSummary s = TrainRsDiffuser(d, o, dir / "resumed", true);
  EXPECT_EQ(s.first_step, 5);
  EXPECT_EQ(s.last_step, 10);
  ExpectSameWeights(LatestCheckpoint(dir / "straight"), LatestCheckpoint(dir / "resumed"));
}

TEST(RsDiffuserTraining, KilledRunResumesToTheSameFilesAndLog) {
  testing::TempDir dir;
  const data::OfflineDataset d = testing::BranchDataset(1, 20);
  RsDiffuserOptions o = testing::SmallOptions(10);
  o.train.log_every = 3;
  o.train.checkpoint_every = 4;  // checkpoints 4, 8, 10; log rows 3, 6, 9, 10
  o.model.ranking_critic = "clean";
  TrainRsDiffuser(d, o, dir / "straight", false);
  fs::copy(dir / "straight", dir / "killed", fs::copy_options::recursive);
  fs::remove_all(dir / "killed" / "checkpoints" / "00000008");
  fs::remove_all(dir / "killed" / "checkpoints" / "00000010");
  core::WriteFileAtomic(dir / "killed" / "checkpoints" / "latest", "00000004\n");
  const TrainSummary s = TrainRsDiffuser(d, o, dir / "killed", true);
  EXPECT_EQ(s.first_step, 4);
  const std::string straight_log = testing::LogWithoutTimings(dir / "straight" / "train_log.csv");
  EXPECT_EQ(std::count(straight_log.begin(), straight_log.end(), '\n'), 5) << straight_log;  // header + 4 rows
  EXPECT_EQ(straight_log, testing::LogWithoutTimings(dir / "killed" / "train_log.csv"));
  const auto same_file = [&](const char* file) {
    return core::ReadFile(LatestCheckpoint(dir / "straight") / file) ==
           core::ReadFile(LatestCheckpoint(dir / "killed") / file);
  };
  EXPECT_TRUE(same_file("model.pt")) << "weights differ";
  // train_state.pt holds the same tensors, but LibTorch writes Adam's per-parameter state in the
  // order of a pointer-keyed map, so its bytes (and the size train_state.json records) may be
  // ordered differently. What matters is that the state behaves the same: two more steps from
  // each checkpoint must give byte-identical weights and the same sampler and generator state.
  const auto state_without_sizes = [&](const char* run) {
    nlohmann::json meta = nlohmann::json::parse(core::ReadFile(LatestCheckpoint(dir / run) / "train_state.json"));
    meta.erase("files");
    meta.erase("digests");  // of the same bytes
    return meta;
  };
  EXPECT_EQ(state_without_sizes("straight"), state_without_sizes("killed"));
  RsDiffuserOptions longer = o;
  longer.train.steps = 12;
  TrainRsDiffuser(d, longer, dir / "straight", true);
  TrainRsDiffuser(d, longer, dir / "killed", true);
  EXPECT_TRUE(same_file("model.pt")) << "weights differ two steps after the resume: optimizer state differs";
  EXPECT_EQ(state_without_sizes("straight"), state_without_sizes("killed"));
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
  o.model.ranking_critic = "clean";  // learns the same targets, on clean windows
  TrainRsDiffuser(d, o, dir / "run", false);
  RsDiffuser model = RsDiffuser::LoadWeights(LatestCheckpoint(dir / "run"));
  data::WindowSampler sampler(d, testing::kBranchLength, std::vector<double>(d.size(), 0.0),
                              model.shape().normalizer, 0);
  const at::Tensor plans = sampler.Gather(risky_starts).plan;
  const auto cvar = [&](const at::Tensor& unit_quantiles) {
    const at::Tensor raw = model.shape().return_scale.FromUnit(unit_quantiles.mean(0, true));
    return risk::ParseRisk("cvar:0.1").Apply(raw).item<double>();
  };
  torch::NoGradGuard no_grad;
  const at::Tensor t_min = torch::full({plans.size(0)}, o.model.schedule.t_min, torch::kFloat32);
  EXPECT_NEAR(cvar(model.critic()->forward(plans, t_min)), -1.0, 0.25) << "guiding critic";
  EXPECT_NEAR(cvar(model.CriticQuantiles(plans)), -1.0, 0.25) << "ranking critic";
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
  PrepareToPlan({&a, &b}, p, 5);
  const at::Tensor obs = torch::zeros({3, 2});
  const PlanResult ra = a.Plan(obs), rb = b.Plan(obs);
  EXPECT_TRUE(torch::equal(ra.plans, rb.plans));
  EXPECT_TRUE(torch::equal(ra.actions, rb.actions));
  EXPECT_TRUE(torch::equal(ra.quantiles, rb.quantiles));
  EXPECT_TRUE(torch::equal(ra.plans.select(1, 0), obs));  // frame 0 is the given state
}

// With C candidates per state the plan kept is the one of highest ρ (argmax, not argmin, not the
// first): planning C copies of one state with one candidate each draws the same C candidates (the
// same [C, H+1, D] noise from the same seed), so their ρ values are the candidates' ρ, and the kept
// plan must equal the candidate with the largest one. Checked for a lower-tail and an upper-tail
// risk, and for `none`, which ranks by the mean (issue #17: no test caught an argmin).
TEST(RsDiffuserPlanning, KeepsTheCandidateOfHighestRho) {
  testing::TempDir dir;
  TrainRsDiffuser(testing::BranchDataset(2, 40), testing::SmallOptions(60), dir / "run", false);
  RsDiffuser model = RsDiffuser::LoadWeights(LatestCheckpoint(dir / "run"));
  constexpr int64_t kCandidates = 6;
  for (const std::string risk : {"cvar:0.1", "upper:0.1", "none"}) {
    SCOPED_TRACE(risk);
    PlanOptions p;
    p.risk = risk;
    p.sampler.guide_scale = risk == "none" ? 0.0 : 1.0;
    p.sampler.steps = 4;
    p.candidates = 1;
    model.SetPlanOptions(p);
    model.SetInferenceSeed(21);
    const PlanResult each = model.Plan(torch::zeros({kCandidates, 2}));  // the C candidates, one per row
    p.candidates = static_cast<int>(kCandidates);
    model.SetPlanOptions(p);
    model.SetInferenceSeed(21);
    const PlanResult kept = model.Plan(torch::zeros({1, 2}));
    const int64_t best = each.rho.argmax().item<int64_t>();
    const int64_t worst = each.rho.argmin().item<int64_t>();
    ASSERT_GT(each.rho[best].item<double>() - each.rho[worst].item<double>(), 1e-4) << "candidates must differ";
    EXPECT_TRUE(torch::allclose(kept.plans[0], each.plans[best], 1e-5, 1e-5));
    EXPECT_NEAR(kept.rho[0].item<double>(), each.rho[best].item<double>(), 1e-5);
  }
}

// A guided risk at w = 0 would label unguided plans with a risk; Plan refuses it (issue #17).
TEST(RsDiffuserPlanning, GuidedRiskWithZeroScaleIsAnError) {
  testing::TempDir dir;
  TrainRsDiffuser(testing::BranchDataset(2, 20), testing::SmallOptions(4), dir / "run", false);
  RsDiffuser model = RsDiffuser::LoadWeights(LatestCheckpoint(dir / "run"));
  PlanOptions p;  // risk cvar:0.1, w = 0: the library defaults
  model.SetPlanOptions(p);
  RSD_EXPECT_ERROR(model.Plan(torch::zeros({1, 2})), "w = 0");
  p.risk = "none";
  model.SetPlanOptions(p);
  EXPECT_EQ(model.Plan(torch::zeros({1, 2})).plans.size(0), 1);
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

// The branch task with infos/risky set on the risky branch's frames past its first half (x < −0.5).
data::OfflineDataset BranchWithRiskyFrames(uint64_t seed, int episodes) {
  data::OfflineDataset d = testing::BranchDataset(seed, episodes);
  d.infos["risky"].assign(d.size(), 0.0F);
  for (int64_t row = 0; row < d.size(); ++row) d.infos["risky"][row] = d.Observation(row)[0] < -0.5F ? 1.0F : 0.0F;
  return d;
}

// critic_input, critic_risky_head and the head's weights live in the model file: a reloaded model
// plans exactly as the trained one, and the fused and LibTorch paths agree in clean-critic mode.
TEST(RsDiffuserTraining, CleanCriticWithRiskyHeadRoundTripsAndBothKernelPathsAgree) {
  testing::TempDir dir;
  RsDiffuserOptions o = testing::SmallOptions(6);
  o.model.critic_input = "clean";
  o.model.critic_risky_head = 0.5;
  o.train.critic_risky_fraction = 0.5;
  TrainRsDiffuser(BranchWithRiskyFrames(2, 20), o, dir / "run", false);
  RsDiffuser a = RsDiffuser::LoadWeights(LatestCheckpoint(dir / "run"));
  EXPECT_EQ(a.options().critic_input, "clean");
  EXPECT_DOUBLE_EQ(a.options().critic_risky_head, 0.5);
  EXPECT_NE(a.critic()->named_parameters().find("frame_flag_head.weight"), nullptr);
  a.SaveWeights(dir / "copy");
  RsDiffuser b = RsDiffuser::LoadWeights(dir / "copy");
  RsDiffuser c = RsDiffuser::LoadWeights(dir / "copy");
  PlanOptions p;
  p.risk = "cvar:0.1";
  p.sampler.guide_scale = 3.0;
  p.candidates = 2;
  a.SetPlanOptions(p);
  b.SetPlanOptions(p);
  p.fused = false;
  c.SetPlanOptions(p);
  for (RsDiffuser* m : {&a, &b, &c}) m->SetInferenceSeed(5);
  const at::Tensor obs = torch::zeros({3, 2});
  const PlanResult ra = a.Plan(obs), rb = b.Plan(obs), rc = c.Plan(obs);
  EXPECT_TRUE(torch::equal(ra.plans, rb.plans));
  // The two paths round differently (~1e-6 per product) and 20 guided steps at scale 3, through the
  // clean critic's Jacobian, amplify it: up to 2e-4 has been seen, depending on the trained weights.
  // 1e-3 still separates agreement from a wrong path, whose plans differ by the samples' own O(1) spread.
  EXPECT_TRUE(torch::allclose(ra.plans, rc.plans, 1e-3, 1e-3)) << (ra.plans - rc.plans).abs().amax({1, 2});
}

// The auxiliary head learns which frames are risky: after 300 steps its cross-entropy on clean
// windows is under a third of the base rate's entropy (what logits that ignore the input reach).
TEST(RsDiffuserTraining, RiskyHeadLearnsWhichFramesAreRisky) {
  testing::TempDir dir;
  const data::OfflineDataset d = BranchWithRiskyFrames(4, 40);
  RsDiffuserOptions o = testing::SmallOptions(300);
  o.model.critic_risky_head = 1.0;
  TrainRsDiffuser(d, o, dir / "run", false);
  RsDiffuser model = RsDiffuser::LoadWeights(LatestCheckpoint(dir / "run"));
  data::WindowSampler sampler(d, testing::kBranchLength, std::vector<double>(d.size(), 0.0), model.shape().normalizer, 0);
  sampler.SetFrameFlags(d.infos.at("risky"));
  std::vector<int64_t> rows(d.size());
  for (int64_t t = 0; t < d.size(); ++t) rows[t] = t;
  const data::PlanBatch b = sampler.Gather(rows);
  torch::NoGradGuard no_grad;
  const at::Tensor t = torch::full({b.plan.size(0)}, o.model.schedule.t_min, torch::kFloat32);
  const at::Tensor logits = model.critic()->ForwardWithFrameFlags(b.plan, t).second;
  const double bce = torch::binary_cross_entropy_with_logits(logits, b.frame_flags).item<double>();
  const double q = b.frame_flags.mean().item<double>();
  const double entropy = -(q * std::log(q) + (1 - q) * std::log(1 - q));
  EXPECT_LT(bce, entropy / 3) << "base rate " << q;
}

// A ranking model's critic scores the plans (in this model's unit scale) while guidance keeps this
// model's critic; a ranker that normalizes states differently is refused.
TEST(RsDiffuserPlanning, RankingModelScoresThePlans) {
  testing::TempDir dir;
  const data::OfflineDataset d = testing::BranchDataset(2, 20);
  RsDiffuserOptions o = testing::SmallOptions(4);
  TrainRsDiffuser(d, o, dir / "guide", false);
  o.model.critic_input = "clean";
  o.train.seed = 1;
  TrainRsDiffuser(d, o, dir / "rank", false);
  RsDiffuser guide = RsDiffuser::LoadWeights(LatestCheckpoint(dir / "guide"));
  auto ranker = std::make_shared<RsDiffuser>(RsDiffuser::LoadWeights(LatestCheckpoint(dir / "rank")));
  const at::Tensor plans = torch::randn({5, testing::kBranchLength + 1, 2});
  const at::Tensor own = guide.CriticQuantiles(plans);
  guide.SetRankingModel(ranker);
  const at::Tensor expected =
      guide.shape().return_scale.ToUnit(ranker->shape().return_scale.FromUnit(ranker->CriticQuantiles(plans)));
  EXPECT_TRUE(torch::allclose(guide.CriticQuantiles(plans), expected, 1e-5, 1e-6));
  EXPECT_FALSE(torch::allclose(guide.CriticQuantiles(plans), own, 1e-3, 1e-3));
  PlanOptions p;
  p.candidates = 3;
  p.sampler.guide_scale = 1.0;
  guide.SetPlanOptions(p);
  const PlanResult r = guide.Plan(torch::zeros({2, 2}));
  EXPECT_TRUE(torch::allclose(r.quantiles, guide.shape().return_scale.FromUnit(guide.CriticQuantiles(
                                                 guide.shape().normalizer.Normalize(r.plans))), 1e-4, 1e-4));
  data::OfflineDataset shifted = d;
  for (float& v : shifted.observations) v += 1.0F;
  TrainRsDiffuser(shifted, o, dir / "other", false);
  RSD_EXPECT_ERROR(guide.SetRankingModel(std::make_shared<RsDiffuser>(RsDiffuser::LoadWeights(LatestCheckpoint(dir / "other")))),
                   "normalizes states differently");
}

// model.critic_time_power moves the guiding critic's diffusion times and nothing before them: the
// first step's planner update is the default's (the critic's own draw comes after the planner's),
// the critic trains to other weights, and the power survives the model file.
TEST(RsDiffuserTraining, CriticTimePowerTrainsTheCriticOnItsOwnTimes) {
  testing::TempDir dir;
  const data::OfflineDataset d = testing::BranchDataset(2, 20);
  RsDiffuserOptions o = testing::SmallOptions(1);
  TrainRsDiffuser(d, o, dir / "uniform", false);
  o.model.critic_time_power = 3.0;
  TrainRsDiffuser(d, o, dir / "cubed", false);
  RsDiffuser uniform = RsDiffuser::LoadWeights(LatestCheckpoint(dir / "uniform"));
  RsDiffuser cubed = RsDiffuser::LoadWeights(LatestCheckpoint(dir / "cubed"));
  EXPECT_DOUBLE_EQ(uniform.options().critic_time_power, 1.0);
  EXPECT_DOUBLE_EQ(cubed.options().critic_time_power, 3.0);
  EXPECT_TRUE(SameParameters(*uniform.planner_ema(), *cubed.planner_ema()));
  EXPECT_FALSE(SameParameters(*uniform.critic(), *cubed.critic()));
  cubed.SaveWeights(dir / "copy");
  EXPECT_DOUBLE_EQ(RsDiffuser::LoadWeights(dir / "copy").options().critic_time_power, 3.0);
}

// model.ranking_critic = "clean" adds a critic and nothing else: planner, guiding critic and inverse
// dynamics train to the same weights as without it (it is built last and draws no noise), so
// single-candidate plans are identical; the quantiles that rank and that a plan reports are the
// ranking critic's, on the fused and the LibTorch path alike, and survive the model file.
TEST(RsDiffuserTraining, RankingCriticRanksAndChangesNothingElse) {
  testing::TempDir dir;
  const data::OfflineDataset d = testing::BranchDataset(2, 20);
  RsDiffuserOptions o = testing::SmallOptions(8);
  TrainRsDiffuser(d, o, dir / "plain", false);
  o.model.ranking_critic = "clean";
  TrainRsDiffuser(d, o, dir / "ranked", false);
  RsDiffuser plain = RsDiffuser::LoadWeights(LatestCheckpoint(dir / "plain"));
  RsDiffuser ranked = RsDiffuser::LoadWeights(LatestCheckpoint(dir / "ranked"));
  ASSERT_TRUE(ranked.ranking_critic());
  EXPECT_FALSE(plain.ranking_critic());
  EXPECT_EQ(ranked.options().ranking_critic, "clean");
  EXPECT_TRUE(SameParameters(*plain.planner_ema(), *ranked.planner_ema()));
  EXPECT_TRUE(SameParameters(*plain.critic(), *ranked.critic()));
  EXPECT_TRUE(SameParameters(*plain.invdyn().module(), *ranked.invdyn().module()));
  EXPECT_NE(core::ReadFile(dir / "ranked" / "train_log.csv").find("ranking_critic_loss"), std::string::npos);

  PlanOptions p;
  p.risk = "cvar:0.1";
  p.sampler.guide_scale = 2.0;
  PrepareToPlan({&plain, &ranked}, p, 3);
  const at::Tensor obs = torch::zeros({3, 2});
  const PlanResult rp = plain.Plan(obs), rr = ranked.Plan(obs);
  EXPECT_TRUE(torch::equal(rp.plans, rr.plans));
  const at::Tensor normalized = ranked.shape().normalizer.Normalize(rr.plans);
  const at::Tensor t_min = torch::full({normalized.size(0)}, o.model.schedule.t_min, torch::kFloat32);
  torch::NoGradGuard no_grad;
  const at::Tensor by_ranker = ranked.ranking_critic()->forward(normalized, t_min);
  EXPECT_TRUE(torch::allclose(ranked.CriticQuantiles(normalized), by_ranker, 1e-4, 1e-5));
  EXPECT_TRUE(torch::allclose(rr.quantiles, ranked.shape().return_scale.FromUnit(by_ranker), 1e-4, 1e-4));
  EXPECT_FALSE(torch::allclose(rr.quantiles, rp.quantiles, 1e-3, 1e-3));

  ranked.SaveWeights(dir / "copy");
  RsDiffuser copy = RsDiffuser::LoadWeights(dir / "copy");
  RsDiffuser libtorch = RsDiffuser::LoadWeights(dir / "copy");
  p.candidates = 3;
  PrepareToPlan({&ranked, &copy}, p, 7);
  p.fused = false;
  PrepareToPlan({&libtorch}, p, 7);
  const PlanResult a = ranked.Plan(obs), b = copy.Plan(obs), c = libtorch.Plan(obs);
  EXPECT_TRUE(torch::equal(a.plans, b.plans));
  EXPECT_TRUE(torch::equal(a.quantiles, b.quantiles));
  EXPECT_TRUE(torch::allclose(a.plans, c.plans, 1e-4, 1e-4));
  EXPECT_TRUE(torch::allclose(a.quantiles, c.quantiles, 1e-3, 1e-3));
}

// `rsd plan --score --noise-time`: windows noised to time t and scored by the guiding critic at t.
// Two sets of windows that share frame 0 (the condition) and differ in every later frame score
// almost alike at t = 1 (x_1 keeps α(1) ≈ 0.007 of the plan) and far apart at t_min (the plans
// themselves); a time outside [t_min, 1] is an error naming the range.
TEST(RsDiffuserTraining, NoisedCriticQuantilesSeeLessOfThePlanAtHigherNoise) {
  testing::TempDir dir;
  const data::OfflineDataset d = testing::BranchDataset(2, 20);
  const RsDiffuserOptions o = testing::SmallOptions(8);
  TrainRsDiffuser(d, o, dir / "run", false);
  RsDiffuser model = RsDiffuser::LoadWeights(LatestCheckpoint(dir / "run"));
  const int64_t frames = o.model.horizon + 1;
  at::Tensor a = torch::randn({16, frames, 2}, at::detail::createCPUGenerator(1), torch::kFloat32);
  at::Tensor b = torch::randn({16, frames, 2}, at::detail::createCPUGenerator(2), torch::kFloat32);
  b.select(1, 0).copy_(a.select(1, 0));
  const auto gap = [&](double t) {
    model.SetInferenceSeed(5);
    const at::Tensor qa = model.NoisedCriticQuantiles(a, t);
    model.SetInferenceSeed(5);
    const at::Tensor qb = model.NoisedCriticQuantiles(b, t);
    return (qa - qb).abs().mean().item<double>();
  };
  const double at_t_min = gap(o.model.schedule.t_min), at_one = gap(1.0);
  EXPECT_GT(at_t_min, 10 * at_one) << "t_min " << at_t_min << ", t = 1 " << at_one;
  RSD_EXPECT_ERROR(model.NoisedCriticQuantiles(a, 1.5), "[t_min");
  RSD_EXPECT_ERROR(model.NoisedCriticQuantiles(a, 0.0), "[t_min");
}

// train.row_groups splits a step's rows into groups computed apart (one thread each) and combines
// their gradients with the weights of each loss's mean. Property: for every parameter the combined
// gradient is the whole batch's gradient up to float rounding, and the generator ends where the
// one-group step leaves it — with groups of unequal size, the rows without a successor (which the
// inverse dynamics' mean skips) all in the first group, the diffusion decoder drawing inside its
// half, a ranking critic, and the critic on a batch of its own. Weighing the inverse dynamics by
// rows instead of successors, or drawing a group's noise for its own rows only, fails it.
TEST(RsDiffuserTraining, RowGroupsGiveTheWholeBatchGradient) {
  testing::TempDir dir;
  const data::OfflineDataset d = testing::BranchDataset(2, 20);
  RsDiffuserOptions o = testing::SmallOptions(1);
  o.model.invdyn.kind = "diffusion";
  o.model.ranking_critic = "clean";
  TrainRsDiffuser(d, o, dir / "run", false);
  RsDiffuser model = RsDiffuser::LoadWeights(LatestCheckpoint(dir / "run"));
  std::vector<double> returns(d.size());
  for (size_t i = 0; i < returns.size(); ++i) returns[i] = std::sin(0.37 * static_cast<double>(i));
  data::WindowSampler sampler(d, testing::kBranchLength, returns, model.shape().normalizer, 0);
  std::vector<int64_t> all(d.size());
  for (int64_t t = 0; t < d.size(); ++t) all[t] = t;
  const data::PlanBatch every = sampler.Gather(all);
  std::vector<int64_t> rows;  // 6 windows without a successor first (in the first group), then others: 37 rows
  for (int64_t t = 0; t < d.size() && rows.size() < 6; ++t) {
    if (every.has_next[t].item<float>() == 0.0F) rows.push_back(t);
  }
  ASSERT_EQ(rows.size(), 6U);
  for (int64_t t = 0; static_cast<int64_t>(rows.size()) < 37; t = (t + 7) % d.size()) {
    if (every.has_next[t].item<float>() != 0.0F) rows.push_back(t);
  }
  const data::PlanBatch batch = sampler.Gather(rows);
  std::vector<int64_t> critic_rows(rows.rbegin(), rows.rend());
  const data::PlanBatch critic_batch = sampler.Gather(critic_rows);

  std::vector<at::Tensor> params = model.planner()->parameters();
  const std::vector<std::shared_ptr<torch::nn::Module>> modules = {model.critic().ptr(), model.invdyn().module(),
                                                                    model.ranking_critic().ptr()};
  for (const auto& module : modules) {
    for (const at::Tensor& p : module->parameters()) params.push_back(p);
  }
  for (const bool own_critic_batch : {false, true}) {
    const auto step = [&](int groups, std::vector<at::Tensor>& grads, double& next_draw) {
      for (at::Tensor& p : params) p.mutable_grad() = at::Tensor();
      at::Generator generator = at::detail::createCPUGenerator(11);
      const Losses l = model.ComputeLossesAndGradients(batch, generator, own_critic_batch ? &critic_batch : nullptr,
                                                       groups);
      grads.clear();
      for (const at::Tensor& p : params) grads.push_back(p.grad().defined() ? p.grad().clone() : at::zeros_like(p));
      next_draw = torch::rand({1}, generator).item<double>();
      return std::vector<double>{l.planner.item<double>(), l.critic.item<double>(), l.invdyn.item<double>(),
                                 l.ranking_critic.item<double>()};
    };
    std::vector<at::Tensor> whole, grouped;
    double whole_next = 0, grouped_next = 0;
    const std::vector<double> whole_losses = step(1, whole, whole_next);
    const std::vector<double> grouped_losses = step(3, grouped, grouped_next);
    EXPECT_EQ(whole_next, grouped_next) << "the generator must end where the one-group step leaves it";
    for (size_t i = 0; i < whole_losses.size(); ++i) {
      EXPECT_NEAR(grouped_losses[i], whole_losses[i], 1e-5 * std::max(1.0, std::abs(whole_losses[i]))) << "loss " << i;
    }
    int nonzero = 0;
    for (size_t i = 0; i < params.size(); ++i) {
      const double norm = whole[i].norm().item<double>();
      const double error = (grouped[i] - whole[i]).norm().item<double>();
      if (norm > 0) ++nonzero;
      EXPECT_LE(error, 1e-4 * norm + 1e-9) << "parameter " << i << " (own critic batch " << own_critic_batch
                                           << "): |Δg| " << error << " against |g| " << norm;
    }
    EXPECT_GT(nonzero, static_cast<int>(params.size()) / 2);
  }
}

TEST(RsDiffuserErrors, RiskyCriticOptionsNeedRiskyFlags) {
  testing::TempDir dir;
  RsDiffuserOptions o = testing::SmallOptions(2);
  o.train.critic_risky_fraction = 0.5;
  RSD_EXPECT_ERROR(TrainRsDiffuser(testing::BranchDataset(1, 10), o, dir / "a", false), "lacks the column infos/risky");
  o.train.critic_risky_fraction = 0.0;
  o.model.critic_risky_head = 1.0;
  RSD_EXPECT_ERROR(TrainRsDiffuser(testing::BranchDataset(1, 10), o, dir / "b", false), "lacks the column infos/risky");
  core::Config bad = core::Config::FromString("[model]\ncritic_input = \"blurry\"\n");
  RSD_EXPECT_ERROR(ReadRsDiffuserOptions(bad), "model.critic_input");
  core::Config bad_power = core::Config::FromString("[model]\ncritic_time_power = 0\n");
  RSD_EXPECT_ERROR(ReadRsDiffuserOptions(bad_power), "model.critic_time_power must lie in [0.1, 10]");
  core::Config bad_ranker = core::Config::FromString("[model]\nranking_critic = \"noisy\"\n");
  RSD_EXPECT_ERROR(ReadRsDiffuserOptions(bad_ranker), "model.ranking_critic");
}

TEST(RsDiffuserErrors, DatasetDimensionsMustMatchCheckpoint) {
  testing::TempDir dir;
  TrainRsDiffuser(testing::BranchDataset(1, 10), testing::SmallOptions(2), dir / "run", false);
  const data::OfflineDataset other = testing::RandomEpisodes(1, 5, 10, /*obs_dim=*/3, /*act_dim=*/1);
  RsDiffuserOptions more = testing::SmallOptions(4);
  RSD_EXPECT_ERROR(TrainRsDiffuser(other, more, dir / "run", true), "has observations of width 3");
}

TEST(RsDiffuserErrors, TruncatedOrCorruptCheckpointIsAClearError) {
  testing::TempDir dir;
  TrainRsDiffuser(testing::BranchDataset(1, 10), testing::SmallOptions(2), dir / "run", false);
  const fs::path ckpt = LatestCheckpoint(dir / "run");
  // One byte changed, size kept: the digest in model.json catches it before LibTorch parses the file.
  const std::string weights = core::ReadFile(ckpt / "model.pt");
  std::string flipped = weights;
  flipped[flipped.size() / 3] = static_cast<char>(flipped[flipped.size() / 3] ^ 0x5A);
  core::WriteFileAtomic(ckpt / "model.pt", flipped);
  RSD_EXPECT_ERROR(RsDiffuser::LoadWeights(ckpt), "does not match the digest");
  core::WriteFileAtomic(ckpt / "model.pt", weights);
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
