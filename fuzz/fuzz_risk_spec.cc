// libFuzzer harness: the risk-spec parser (`--risk`, plan.risk) and the weights it gives over
// quantiles. Input: the spec text.
#include <cmath>
#include <string_view>

#include "fuzz_common.h"
#include "rsd/risk/risk_measure.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  rsd::fuzz::ExpectOnlyRsdErrors([&] {
    for (const rsd::risk::RiskMeasure& measure : rsd::risk::ParseRiskList(text)) {
      for (int n : {1, 2, 7, 32}) {
        double total = 0;
        for (double w : measure.Weights(n)) {
          if (!std::isfinite(w)) std::abort();  // a parsed measure must weigh quantiles finitely
          total += w;
        }
        if (std::abs(total - 1.0) > 1e-6) std::abort();  // every risk measure is a weighted mean
      }
      rsd::risk::ParseRisk(measure.ToString());  // what it prints, it reads back
    }
  });
  return 0;
}
