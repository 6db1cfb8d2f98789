// The environment registry: one entry per benchmark name.
#include "rsd/core/error.h"
#include "rsd/envs/env.h"
#include "rsd/envs/point_mass.h"

namespace rsd::envs {

std::vector<std::string> EnvNames() { return {"risky-pointmass"}; }

std::unique_ptr<Env> MakeEnv(std::string_view name, core::Config& config) {
  if (name == "risky-pointmass") return std::make_unique<RiskyPointMass>(ReadPointMassOptions(config));
  RSD_FAIL("unknown environment '{}'; registered: {}", name, fmt::join(EnvNames(), ", "));
}

}  // namespace rsd::envs
