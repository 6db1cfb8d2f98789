// Critic calibration: does the return distribution RS-Diffuser's critic predicts for the plan it
// chose match the return that followed? Issue #20 asks why a risk-averse row falls short; a
// guidance gradient can only be as good as the quantiles it climbs.
//
// At every decision the critic gives N ascending quantiles z_1 … z_N, at τ_i = (2i−1)/(2N), of the
// Monte Carlo discounted return-to-go of the chosen plan (paper eq. 6, the critic's training
// target). The evaluation then realises one return-to-go, G_t = Σ_ℓ γ^ℓ r_{t+ℓ} up to the end of
// the episode (cut at the time limit, as eq. 6 cuts the data's episodes). Checks:
//   - coverage: a calibrated critic has P(G ≤ z_i) = τ_i, so the fraction of decisions whose G
//     falls below their own z_i is compared with τ_i (probability integral transform);
//   - CVaR_α and mean, predicted against realised, over a set of decisions. The predicted value
//     is the set's *pooled* prediction — every decision's N quantiles as N equally likely atoms,
//     pooled — because the realised G of the set are draws from that mixture, and CVaR of a
//     mixture is not the mean of the parts' CVaRs (it is lower). Sets: the first decision of
//     every episode (the task's start distribution), all decisions, and five bins of decisions
//     sorted by their own predicted CVaR_α (does a plan the critic rates safer turn out safer?);
//   - Spearman rank correlation between each decision's predicted mean / CVaR_α and its G.
//
//   eval::PlanRecorder recorder(model);                          // wraps an RsDiffuser
//   eval::EvalRun run = eval::RunEpisodes(env, config, recorder, 100, seed);
//   eval::Calibration c = eval::Calibrate(run, recorder.quantiles(), model.options().gamma, 0.1);
#pragma once

#include <nlohmann/json.hpp>

#include <vector>

#include "rsd/agents/policy.h"
#include "rsd/agents/rs_diffuser/rs_diffuser.h"
#include "rsd/eval/rollout.h"

namespace rsd::eval {

// Plans with an RsDiffuser and keeps the critic quantiles (raw return units) of every plan it
// returned, one row per planned state, in the order eval::RunEpisodes records decision points.
// They are the quantiles the model scored its final plan with (PlanResult.quantiles): its ranking
// critic's when the run has one (or --rank-with's), else the guiding critic's at the lowest noise
// level t_min — not the noisy-plan values guidance climbed at earlier denoising steps.
class PlanRecorder : public agents::Policy {
 public:
  explicit PlanRecorder(agents::RsDiffuser& model) : model_(model) {}
  at::Tensor Act(const at::Tensor& observations) override;
  at::Tensor ActChunk(const at::Tensor& observations) override;
  const std::vector<std::vector<double>>& quantiles() const { return quantiles_; }

 private:
  const agents::PlanResult& Record(const agents::PlanResult& result);
  agents::RsDiffuser& model_;
  std::vector<std::vector<double>> quantiles_;
};

struct PredictedRealised {
  int decisions = 0;
  double predicted_mean = 0, realised_mean = 0;
  double predicted_cvar = 0, realised_cvar = 0;  // CVaR_α (pooled prediction; empirical realised)
};

struct Calibration {
  double gamma = 0.99, alpha = 0.1;
  int quantiles = 0;
  std::vector<double> tau;       // [N] τ_i
  std::vector<double> coverage;  // [N] fraction of decisions with G ≤ z_i
  double coverage_error = 0;     // mean over i of |coverage_i − τ_i|
  PredictedRealised first_decision, all_decisions;
  std::vector<PredictedRealised> by_predicted_cvar;  // bins, lowest predicted CVaR first
  double rank_correlation_mean = 0, rank_correlation_cvar = 0;  // Spearman, prediction vs G
  std::vector<double> realised;  // [decisions] G_t per decision point (not written to JSON)
};

// `quantiles` holds one ascending row of N values per entry of run.decision_points. Throws an
// rsd::Error naming the mismatch when the counts or row widths disagree.
Calibration Calibrate(const EvalRun& run, const std::vector<std::vector<double>>& quantiles, double gamma,
                      double alpha = 0.1, int bins = 5);

// Discounted returns-to-go of one episode's rewards, G_t for every step t.
std::vector<double> ReturnsToGo(const std::vector<double>& rewards, double gamma);

nlohmann::json ToJson(const Calibration& c);

}  // namespace rsd::eval
