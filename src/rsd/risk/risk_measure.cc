#include "rsd/risk/risk_measure.h"

#include <torch/torch.h>

#include <cmath>

#include "rsd/core/error.h"
#include "rsd/core/text.h"

namespace rsd::risk {
namespace {

constexpr const char* kAcceptedForms =
    "accepted forms: cvar:ALPHA, upper:ALPHA, var:ALPHA (ALPHA in (0, 1]), mean, wang:ETA "
    "(e.g. cvar:0.1, upper:0.1, var:0.05, wang:-0.75)";

double NormalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// Inverse standard normal CDF by bisection on erfc: exact enough (1e-12) and dependency-free.
double NormalQuantile(double p) {
  if (p <= 0.0) return -INFINITY;
  if (p >= 1.0) return INFINITY;
  double lo = -40.0, hi = 40.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (NormalCdf(mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

std::vector<double> QuantileMidpoints(int num_quantiles) {
  RSD_CHECK(num_quantiles > 0, "the number of quantiles must be positive, got {}", num_quantiles);
  std::vector<double> tau(num_quantiles);
  for (int i = 0; i < num_quantiles; ++i) tau[i] = (2.0 * i + 1.0) / (2.0 * num_quantiles);
  return tau;
}

RiskMeasure::RiskMeasure(RiskKind kind, double parameter) : kind_(kind), parameter_(parameter) {
  if (kind == RiskKind::kCvar || kind == RiskKind::kUpper || kind == RiskKind::kVar) {
    RSD_CHECK(parameter > 0.0 && parameter <= 1.0, "risk level alpha must lie in (0, 1], got {}; {}",
              parameter, kAcceptedForms);
  }
  if (kind == RiskKind::kWang) {
    RSD_CHECK(std::isfinite(parameter), "wang eta must be finite; {}", kAcceptedForms);
  }
}

std::string RiskMeasure::ToString() const {
  switch (kind_) {
    case RiskKind::kCvar: return fmt::format("cvar:{}", parameter_);
    case RiskKind::kUpper: return fmt::format("upper:{}", parameter_);
    case RiskKind::kVar: return fmt::format("var:{}", parameter_);
    case RiskKind::kMean: return "mean";
    case RiskKind::kWang: return fmt::format("wang:{}", parameter_);
  }
  return "?";
}

std::vector<double> RiskMeasure::Weights(int num_quantiles) const {
  const std::vector<double> tau = QuantileMidpoints(num_quantiles);
  const int n = num_quantiles;
  std::vector<double> w(n, 0.0);
  // A small slack keeps α = 0.1 with N = 100 (τ_10 = 0.095, τ_11 = 0.105) free of rounding surprises.
  constexpr double kSlack = 1e-12;
  switch (kind_) {
    case RiskKind::kCvar:
    case RiskKind::kUpper: {
      std::vector<int> chosen;
      for (int i = 0; i < n; ++i) {
        const bool in_tail = kind_ == RiskKind::kCvar ? tau[i] <= parameter_ + kSlack
                                                      : tau[i] >= 1.0 - parameter_ - kSlack;
        if (in_tail) chosen.push_back(i);
      }
      if (chosen.empty()) chosen.push_back(kind_ == RiskKind::kCvar ? 0 : n - 1);
      for (int i : chosen) w[i] = 1.0 / static_cast<double>(chosen.size());
      break;
    }
    case RiskKind::kVar: {
      int j = 0;
      for (int i = 0; i < n; ++i) {
        if (tau[i] <= parameter_ + kSlack) j = i;
      }
      w[j] = 1.0;
      break;
    }
    case RiskKind::kMean:
      for (auto& v : w) v = 1.0 / n;
      break;
    case RiskKind::kWang: {
      double previous = 0.0;
      for (int i = 0; i < n; ++i) {
        const double level = static_cast<double>(i + 1) / n;
        // Sampling τ' = Φ(Φ⁻¹(τ) + η) with τ uniform (IQN's convention) gives τ' the CDF
        // Φ(Φ⁻¹(u) − η); each quantile's weight is that CDF's mass over its cell.
        const double g = i + 1 == n ? 1.0 : NormalCdf(NormalQuantile(level) - parameter_);
        w[i] = g - previous;
        previous = g;
      }
      break;
    }
  }
  return w;
}

at::Tensor RiskMeasure::Apply(const at::Tensor& quantiles) const {
  RSD_CHECK(quantiles.dim() >= 1 && quantiles.size(-1) > 0,
            "risk measure {} needs quantiles [..., N], got shape {}", ToString(),
            fmt::format("[{}]", fmt::join(quantiles.sizes(), ", ")));
  const int64_t n = quantiles.size(-1);
  if (!cached_weights_.defined() || cached_weights_.size(0) != n) {
    cached_weights_ = torch::tensor(Weights(static_cast<int>(n)), torch::kFloat64);  // [N]
  }
  return quantiles.matmul(cached_weights_.to(quantiles.options()));
}

RiskMeasure ParseRisk(std::string_view spec) {
  const size_t colon = spec.find(':');
  const std::string name(spec.substr(0, colon));
  if (colon == std::string_view::npos) {
    RSD_CHECK(name == "mean", "unknown risk measure '{}'; {}", spec, kAcceptedForms);
    return RiskMeasure(RiskKind::kMean, 0.0);
  }
  const std::string value_text(spec.substr(colon + 1));
  double value = 0.0;
  size_t parsed = 0;
  try {
    value = std::stod(value_text, &parsed);
  } catch (const std::exception&) {
    parsed = 0;
  }
  RSD_CHECK(parsed == value_text.size() && !value_text.empty(),
            "risk measure '{}': '{}' is not a number; {}", spec, value_text, kAcceptedForms);
  if (name == "cvar" || name == "upper" || name == "var") {
    RSD_CHECK(value > 0.0 && value <= 1.0, "risk measure '{}': the level alpha must lie in (0, 1], got {}; {}", spec,
              value_text, kAcceptedForms);
  }
  if (name == "cvar") return RiskMeasure(RiskKind::kCvar, value);
  if (name == "upper") return RiskMeasure(RiskKind::kUpper, value);
  if (name == "var") return RiskMeasure(RiskKind::kVar, value);
  if (name == "wang") return RiskMeasure(RiskKind::kWang, value);
  RSD_FAIL("unknown risk measure '{}'; {}", spec, kAcceptedForms);
}

std::vector<RiskMeasure> ParseRiskList(std::string_view specs) {
  std::vector<RiskMeasure> out;
  for (const std::string& item : core::SplitList(specs)) {
    RSD_CHECK(!item.empty(), "risk list '{}' has an empty entry", specs);
    out.push_back(ParseRisk(item));
  }
  return out;
}

}  // namespace rsd::risk
