// Every RS-Diffuser preset shipped in configs/ is a valid configuration for every data quality:
// each parses, its keys (those of every [quality.<q>] table included) are all read by the options
// reader, and the options it resolves pass validation. A typo in a preset fails here, not in a
// user's first training run.
#include <filesystem>

#include "rsd/agents/rs_diffuser/options.h"
#include "rsd/core/config.h"
#include "test_util.h"

namespace rsd::agents {
namespace {

TEST(Presets, EveryPresetIsValidForEveryQuality) {
  const std::filesystem::path configs = std::filesystem::path(RSD_SOURCE_DIR) / "configs";
  int presets = 0;
  for (const auto& entry : std::filesystem::directory_iterator(configs)) {
    if (entry.path().extension() != ".toml") continue;  // configs/collect/ holds behaviour presets
    ++presets;
    for (const char* quality : {"medium", "expert", "mixed", ""}) {
      SCOPED_TRACE(entry.path().filename().string() + " with " + (*quality ? quality : "no") + " quality");
      core::Config config = core::Config::FromFile(entry.path());
      config.ApplyVariant("quality", quality);
      const RsDiffuserOptions options = ReadRsDiffuserOptions(config);
      EXPECT_NO_THROW(config.CheckAllUsed());
      EXPECT_GT(options.train.steps, 0);
    }
  }
  EXPECT_GE(presets, 10);  // a preset per task (5) at CPU and at paper scale
}

}  // namespace
}  // namespace rsd::agents
