#include "rsd/eval/calibration.h"

#include <cmath>

#include "rsd/core/rng.h"
#include "test_util.h"

namespace rsd::eval {
namespace {

constexpr double kPi = 3.14159265358979323846;

double NormalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }
double NormalPdf(double x) { return std::exp(-0.5 * x * x) / std::sqrt(2.0 * kPi); }
// Φ⁻¹ by bisection: slow, but exact to 1e-12 and independent of the code under test.
double NormalQuantile(double p) {
  double lo = -10, hi = 10;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (NormalCdf(mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// N quantiles at τ_i = (2i−1)/(2N) of N(mu, 1), as a critic that knows the truth would predict.
std::vector<double> TrueQuantiles(double mu, int n) {
  std::vector<double> z(n);
  for (int i = 0; i < n; ++i) z[i] = mu + NormalQuantile((2.0 * i + 1.0) / (2.0 * n));
  return z;
}

// `episodes` one-step episodes whose single reward is mu_e + N(0, 1), planned once each at step 0,
// with mu_e drawn from U(−spread, spread); `shift` is added to every predicted quantile.
struct Synthetic {
  EvalRun run;
  std::vector<std::vector<double>> quantiles;
};
Synthetic OneStepEpisodes(int episodes, int n, double spread, double shift, uint64_t seed) {
  Synthetic s;
  core::Rng rng(seed);
  for (int e = 0; e < episodes; ++e) {
    const double mu = spread > 0 ? rng.Uniform(-spread, spread) : 0.0;
    EpisodeRecord record;
    record.rewards = {mu + rng.Normal()};
    record.length = 1;
    s.run.episodes.push_back(record);
    s.run.decision_points.push_back({e, 0});
    s.quantiles.push_back(TrueQuantiles(mu + shift, n));
  }
  return s;
}

// A critic that predicts the true quantiles: each τ_i's coverage P(G ≤ z_i) is a binomial
// fraction with mean τ_i, so it lies within 4 standard errors sqrt(τ(1−τ)/n) of τ_i.
TEST(Calibration, TrueQuantilesCoverTheirLevels) {
  const int n = 4000, quantiles = 32;
  const Synthetic s = OneStepEpisodes(n, quantiles, 0.0, 0.0, 7);
  const Calibration c = Calibrate(s.run, s.quantiles, 0.99, 0.1);
  ASSERT_EQ(c.coverage.size(), static_cast<size_t>(quantiles));
  for (int i = 0; i < quantiles; ++i) {
    const double tau = c.tau[i];
    EXPECT_NEAR(tau, (2.0 * i + 1.0) / (2.0 * quantiles), 1e-12);
    EXPECT_NEAR(c.coverage[i], tau, 4 * std::sqrt(tau * (1 - tau) / n)) << "tau " << tau;
  }
  EXPECT_LT(c.coverage_error, 4 * std::sqrt(0.25 / n));
}

// Predicted CVaR_0.1 (the pooled atoms) and realised CVaR_0.1 (the sample) both estimate the true
// CVaR_0.1 of N(0, 1), −φ(Φ⁻¹(0.1))/0.1. The prediction is off only by the quantile grid's
// discretisation (computed here from the grid itself); the sample by its standard error,
// sqrt((Var[G | tail] + (1−α)(VaR − CVaR)²) / (nα)), taken 4 times.
TEST(Calibration, PooledCvarMatchesTheTruthWithinGridAndSampleError) {
  const int n = 4000, quantiles = 32;
  const double alpha = 0.1;
  const Synthetic s = OneStepEpisodes(n, quantiles, 0.0, 0.0, 11);
  const Calibration c = Calibrate(s.run, s.quantiles, 0.99, alpha);
  const double var = NormalQuantile(alpha);
  const double cvar = -NormalPdf(var) / alpha;
  // The grid's own CVaR_α: its lowest atoms, each of mass 1/N, up to mass α.
  const std::vector<double> grid = TrueQuantiles(0.0, quantiles);
  double mass = 0, sum = 0;
  for (double z : grid) {
    const double take = std::min(1.0 / quantiles, alpha - mass);
    if (take <= 0) break;
    sum += take * z;
    mass += take;
  }
  const double grid_cvar = sum / alpha;
  EXPECT_NEAR(c.first_decision.predicted_cvar, grid_cvar, 1e-9);
  EXPECT_NEAR(grid_cvar, cvar, 0.06);  // 32 quantiles resolve the 10 % tail to a few hundredths
  const double tail_var = 1 + var * cvar - cvar * cvar;  // Var[X | X ≤ VaR] of a standard normal
  const double se = std::sqrt((tail_var + (1 - alpha) * (var - cvar) * (var - cvar)) / (n * alpha));
  EXPECT_NEAR(c.first_decision.realised_cvar, cvar, 4 * se);
  EXPECT_NEAR(c.first_decision.predicted_mean, 0.0, 1e-9);
  EXPECT_NEAR(c.first_decision.realised_mean, 0.0, 4 / std::sqrt(n));
  EXPECT_EQ(c.first_decision.decisions, n);
  EXPECT_EQ(c.all_decisions.decisions, n);
}

// A critic one unit too optimistic: the realised return falls below its median far more often than
// half the time (Φ(1) ≈ 0.84), and its CVaR sits a unit above the realised one.
TEST(Calibration, DetectsAnOptimisticCritic) {
  const int n = 4000, quantiles = 32;
  const Synthetic s = OneStepEpisodes(n, quantiles, 0.0, 1.0, 13);
  const Calibration c = Calibrate(s.run, s.quantiles, 0.99, 0.1);
  EXPECT_NEAR(c.coverage[quantiles / 2], NormalCdf(1.0 + NormalQuantile(c.tau[quantiles / 2])), 0.03);
  EXPECT_GT(c.coverage_error, 0.2);
  EXPECT_NEAR(c.first_decision.predicted_cvar - c.first_decision.realised_cvar, 1.0, 0.2);
}

// Decisions whose predicted distributions differ (means spread over [−3, 3]): a critic that knows
// them ranks decisions the way their returns come out, and the bins of lowest predicted CVaR have
// the lowest realised CVaR. With noise 1 around means of variance 3, the rank correlation of mean and
// outcome is about 0.85; 0.7 leaves room for sampling.
TEST(Calibration, RanksDecisionsByTheirPredictedRisk) {
  const Synthetic s = OneStepEpisodes(2000, 16, 3.0, 0.0, 17);
  const Calibration c = Calibrate(s.run, s.quantiles, 0.99, 0.1, 5);
  EXPECT_GT(c.rank_correlation_mean, 0.7);
  EXPECT_GT(c.rank_correlation_cvar, 0.7);
  ASSERT_EQ(c.by_predicted_cvar.size(), 5u);
  for (size_t b = 1; b < c.by_predicted_cvar.size(); ++b) {
    EXPECT_GT(c.by_predicted_cvar[b].realised_cvar, c.by_predicted_cvar[b - 1].realised_cvar) << "bin " << b;
    EXPECT_GT(c.by_predicted_cvar[b].predicted_cvar, c.by_predicted_cvar[b - 1].predicted_cvar) << "bin " << b;
    EXPECT_EQ(c.by_predicted_cvar[b].decisions, 400);
  }
}

// The realised return of a decision is the discounted return-to-go from its own step: rewards
// 1, 2, 4 with γ = 0.5 give G_0 = 1 + 1 + 1 = 3 and G_2 = 4.
TEST(Calibration, RealisedReturnIsTheDiscountedReturnToGoFromTheDecisionStep) {
  EXPECT_EQ(ReturnsToGo({1, 2, 4}, 0.5), (std::vector<double>{3, 4, 4}));
  EvalRun run;
  EpisodeRecord e;
  e.rewards = {1, 2, 4};
  e.length = 3;
  run.episodes.push_back(e);
  run.decision_points = {{0, 0}, {0, 2}};
  const Calibration c = Calibrate(run, {{2.5, 3.5}, {3.5, 4.5}}, 0.5, 0.5, 1);
  EXPECT_EQ(c.realised, (std::vector<double>{3, 4}));
  EXPECT_EQ(c.first_decision.decisions, 1);  // only the step-0 decision
  EXPECT_DOUBLE_EQ(c.coverage[0], 0.0);      // 3 > 2.5 and 4 > 3.5
  EXPECT_DOUBLE_EQ(c.coverage[1], 1.0);      // 3 ≤ 3.5 and 4 ≤ 4.5
}

TEST(Calibration, MismatchedInputsAreClearErrors) {
  EvalRun run;
  EpisodeRecord e;
  e.rewards = {1, 2};
  run.episodes.push_back(e);
  run.decision_points = {{0, 0}, {0, 1}};
  RSD_EXPECT_ERROR(Calibrate(run, {{1.0, 2.0}}, 0.99), "1 rows of critic quantiles for 2 decision points");
  RSD_EXPECT_ERROR(Calibrate(run, {{1.0, 2.0}, {1.0}}, 0.99), "decision 1 has 1 quantiles");
  run.decision_points[1].step = 5;
  RSD_EXPECT_ERROR(Calibrate(run, {{1.0, 2.0}, {1.0, 2.0}}, 0.99), "episode 0 step 5");
  RSD_EXPECT_ERROR(Calibrate(EvalRun{}, {}, 0.99), "planned none");
}

}  // namespace
}  // namespace rsd::eval
