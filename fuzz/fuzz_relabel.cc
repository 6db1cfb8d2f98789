// libFuzzer harness: the dataset-import relabel path (`rsd data import … --relabel`, O-RAAC's
// penalties). Input: the robot, episode flags and every observation, action and reward value
// (NaN, infinities and huge values included) of a small dataset of the right widths, plus the
// env settings' penalty and probability; halfcheetah re-simulates each row in MuJoCo.
#include <fuzzer/FuzzedDataProvider.h>

#include <cstring>

#include "fuzz_common.h"
#include "rsd/core/config.h"
#include "rsd/data/relabel.h"

namespace {

float AnyFloat(FuzzedDataProvider& in) {
  if (in.ConsumeBool()) return in.ConsumeFloatingPointInRange<float>(-3.0F, 3.0F);  // plausible states
  const uint32_t bits = in.ConsumeIntegral<uint32_t>();  // any bit pattern: NaN, inf, denormals
  float value;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  const struct {
    const char* name;
    int obs_dim, act_dim;
  } robots[] = {{"hopper", 11, 3}, {"walker2d", 17, 6}, {"halfcheetah", 17, 6}};
  const auto& robot = robots[in.ConsumeIntegralInRange(0, 2)];
  rsd::data::OfflineDataset d;
  d.obs_dim = robot.obs_dim;
  d.act_dim = robot.act_dim;
  const int rows = in.ConsumeIntegralInRange(1, 24);
  const bool next = in.ConsumeBool();
  for (int r = 0; r < rows; ++r) {
    for (int k = 0; k < d.obs_dim; ++k) d.observations.push_back(AnyFloat(in));
    if (next) {
      for (int k = 0; k < d.obs_dim; ++k) d.next_observations.push_back(AnyFloat(in));
    }
    for (int k = 0; k < d.act_dim; ++k) d.actions.push_back(AnyFloat(in));
    d.rewards.push_back(AnyFloat(in));
    const int end = in.ConsumeIntegralInRange(0, 3);
    d.terminals.push_back(end == 1 ? 1 : 0);
    d.timeouts.push_back(end == 2 ? 1 : 0);
  }
  rsd::core::Config env;
  env.Override("env.penalty=" + std::to_string(in.ConsumeFloatingPointInRange<double>(-1e3, 1e3)));
  env.Override("env.penalty_probability=" + std::to_string(in.ConsumeFloatingPointInRange<double>(-0.5, 1.5)));
  rsd::fuzz::ExpectOnlyRsdErrors([&] {
    const rsd::data::OfflineDataset out = rsd::data::RelabelOraac(d, robot.name, env, in.ConsumeIntegral<uint64_t>());
    if (out.size() != d.size() || out.infos.at("risky").size() != static_cast<size_t>(d.size())) std::abort();
  });
  return 0;
}
