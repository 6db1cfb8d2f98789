#include "rsd/eval/calibration.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "rsd/core/error.h"
#include "rsd/risk/return_metrics.h"
#include "rsd/risk/risk_measure.h"

namespace rsd::eval {

at::Tensor PlanRecorder::Act(const at::Tensor& observations) { return Record(model_.Plan(observations)).actions; }

at::Tensor PlanRecorder::ActChunk(const at::Tensor& observations) {
  return Record(model_.Plan(observations)).action_chunk;
}

const agents::PlanResult& PlanRecorder::Record(const agents::PlanResult& result) {
  const at::Tensor q = result.quantiles.to(torch::kFloat64).contiguous();
  const int64_t rows = q.size(0), n = q.size(1);
  const double* p = q.data_ptr<double>();
  for (int64_t r = 0; r < rows; ++r) quantiles_.emplace_back(p + r * n, p + (r + 1) * n);
  return result;
}

std::vector<double> ReturnsToGo(const std::vector<double>& rewards, double gamma) {
  std::vector<double> g(rewards.size());
  double acc = 0;
  for (size_t t = rewards.size(); t-- > 0;) g[t] = acc = rewards[t] + gamma * acc;
  return g;
}

namespace {

// Ranks 1..n, ties sharing their mean rank.
std::vector<double> Ranks(const std::vector<double>& v) {
  std::vector<size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  std::vector<double> ranks(v.size());
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double mean_rank = 0.5 * static_cast<double>(i + j) + 1.0;
    for (size_t k = i; k <= j; ++k) ranks[order[k]] = mean_rank;
    i = j + 1;
  }
  return ranks;
}

double Spearman(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() < 2) return 0;
  const std::vector<double> ra = Ranks(a), rb = Ranks(b);
  const double ma = risk::Mean(ra), mb = risk::Mean(rb);
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < ra.size(); ++i) {
    sab += (ra[i] - ma) * (rb[i] - mb);
    saa += (ra[i] - ma) * (ra[i] - ma);
    sbb += (rb[i] - mb) * (rb[i] - mb);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

// Predicted (pooled atoms) against realised over the decisions `index` names.
PredictedRealised Compare(const std::vector<size_t>& index, const std::vector<std::vector<double>>& quantiles,
                          const std::vector<double>& realised, double alpha) {
  PredictedRealised p;
  p.decisions = static_cast<int>(index.size());
  if (index.empty()) return p;
  std::vector<double> atoms, outcomes;
  for (size_t d : index) {
    atoms.insert(atoms.end(), quantiles[d].begin(), quantiles[d].end());
    outcomes.push_back(realised[d]);
  }
  p.predicted_mean = risk::Mean(atoms);
  p.predicted_cvar = risk::EmpiricalCvar(atoms, alpha);
  p.realised_mean = risk::Mean(outcomes);
  p.realised_cvar = risk::EmpiricalCvar(outcomes, alpha);
  return p;
}

}  // namespace

Calibration Calibrate(const EvalRun& run, const std::vector<std::vector<double>>& quantiles, double gamma,
                      double alpha, int bins) {
  const size_t decisions = run.decision_points.size();
  RSD_CHECK(decisions > 0, "calibration needs at least one decision; the evaluation planned none");
  RSD_CHECK(quantiles.size() == decisions,
            "calibration got {} rows of critic quantiles for {} decision points: the recorder and the rollout "
            "must see the same plans (one PlanRecorder per evaluation)",
            quantiles.size(), decisions);
  RSD_CHECK(bins >= 1, "calibration needs at least one bin, got {}", bins);
  Calibration c;
  c.gamma = gamma;
  c.alpha = alpha;
  c.quantiles = static_cast<int>(quantiles.front().size());
  RSD_CHECK(c.quantiles >= 1, "calibration needs at least one quantile per decision");
  std::vector<std::vector<double>> rtg(run.episodes.size());
  for (size_t e = 0; e < run.episodes.size(); ++e) rtg[e] = ReturnsToGo(run.episodes[e].rewards, gamma);

  const risk::RiskMeasure cvar(risk::RiskKind::kCvar, alpha);
  const std::vector<double> cvar_weights = cvar.Weights(c.quantiles);
  std::vector<double> own_mean(decisions), own_cvar(decisions);
  std::vector<size_t> all(decisions), first;
  c.realised.resize(decisions);
  c.coverage.assign(c.quantiles, 0.0);
  c.tau = risk::QuantileMidpoints(c.quantiles);
  for (size_t d = 0; d < decisions; ++d) {
    const DecisionPoint& point = run.decision_points[d];
    RSD_CHECK(point.episode >= 0 && static_cast<size_t>(point.episode) < rtg.size() && point.step >= 0 &&
                  static_cast<size_t>(point.step) < rtg[point.episode].size(),
              "decision {} names episode {} step {}, which the evaluation did not run", d, point.episode, point.step);
    const std::vector<double>& z = quantiles[d];
    RSD_CHECK(static_cast<int>(z.size()) == c.quantiles, "decision {} has {} quantiles, decision 0 has {}", d,
              z.size(), c.quantiles);
    const double g = c.realised[d] = rtg[point.episode][point.step];
    for (int i = 0; i < c.quantiles; ++i) c.coverage[i] += g <= z[i] ? 1.0 : 0.0;
    own_mean[d] = risk::Mean(z);
    own_cvar[d] = std::inner_product(z.begin(), z.end(), cvar_weights.begin(), 0.0);
    all[d] = d;
    if (point.step == 0) first.push_back(d);
  }
  for (int i = 0; i < c.quantiles; ++i) {
    c.coverage[i] /= static_cast<double>(decisions);
    c.coverage_error += std::abs(c.coverage[i] - c.tau[i]) / c.quantiles;
  }
  c.first_decision = Compare(first, quantiles, c.realised, alpha);
  c.all_decisions = Compare(all, quantiles, c.realised, alpha);
  std::vector<size_t> by_cvar = all;
  std::stable_sort(by_cvar.begin(), by_cvar.end(), [&](size_t a, size_t b) { return own_cvar[a] < own_cvar[b]; });
  for (int b = 0; b < bins; ++b) {
    const size_t lo = decisions * b / bins, hi = decisions * (b + 1) / bins;
    if (hi > lo) {
      c.by_predicted_cvar.push_back(Compare({by_cvar.begin() + lo, by_cvar.begin() + hi}, quantiles, c.realised, alpha));
    }
  }
  c.rank_correlation_mean = Spearman(own_mean, c.realised);
  c.rank_correlation_cvar = Spearman(own_cvar, c.realised);
  return c;
}

nlohmann::json ToJson(const Calibration& c) {
  const auto pr = [](const PredictedRealised& p) {
    return nlohmann::json{{"decisions", p.decisions},
                          {"predicted_mean", p.predicted_mean},
                          {"realised_mean", p.realised_mean},
                          {"predicted_cvar", p.predicted_cvar},
                          {"realised_cvar", p.realised_cvar}};
  };
  nlohmann::json bins = nlohmann::json::array();
  for (const PredictedRealised& p : c.by_predicted_cvar) bins.push_back(pr(p));
  return {{"gamma", c.gamma},
          {"alpha", c.alpha},
          {"quantiles", c.quantiles},
          {"tau", c.tau},
          {"coverage", c.coverage},
          {"coverage_error", c.coverage_error},
          {"first_decision", pr(c.first_decision)},
          {"all_decisions", pr(c.all_decisions)},
          {"by_predicted_cvar", bins},
          {"rank_correlation_mean", c.rank_correlation_mean},
          {"rank_correlation_cvar", c.rank_correlation_cvar}};
}

}  // namespace rsd::eval
