#include "rsd/agents/run_dir.h"

#include <algorithm>

#include "rsd/agents/checkpoint_layout.h"
#include "rsd/core/error.h"
#include "rsd/core/text.h"

namespace fs = std::filesystem;

namespace rsd::agents {

fs::path SeedDir(const fs::path& run, int64_t seed) { return run / fmt::format("seed_{}", seed); }

std::vector<int64_t> TrainedSeeds(const fs::path& run) {
  RSD_CHECK(fs::is_directory(run), "run directory {} does not exist", run.string());
  std::vector<int64_t> seeds;
  for (const auto& entry : fs::directory_iterator(run)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && name.rfind("seed_", 0) == 0 &&
        HasCheckpoint(entry.path())) {
      seeds.push_back(std::stoll(name.substr(5)));
    }
  }
  RSD_CHECK(!seeds.empty(), "run {} holds no trained seed (no seed_*/checkpoints/latest); run `rsd train` first",
            run.string());
  std::sort(seeds.begin(), seeds.end());
  return seeds;
}

fs::path SeedCheckpoint(const fs::path& run, int64_t seed, int64_t step) {
  const fs::path seed_dir = SeedDir(run, seed);
  if (step == 0) return LatestCheckpoint(seed_dir);
  const fs::path checkpoint = CheckpointDir(seed_dir, step);
  if (fs::is_directory(checkpoint)) return checkpoint;
  const std::vector<int64_t> steps = CheckpointSteps(seed_dir);
  const std::string have = steps.empty() ? std::string("none") : fmt::format("{}", fmt::join(steps, ", "));
  RSD_FAIL("--checkpoint {}: {} has no checkpoint at that step (it has {}); pick one of those or omit "
           "--checkpoint for the latest",
           step, seed_dir.string(), have);
}

int64_t CheckpointStep(const fs::path& checkpoint) {
  const std::string name = checkpoint.filename().string();
  RSD_CHECK(!name.empty() && std::all_of(name.begin(), name.end(), ::isdigit),
            "{} is not a checkpoint folder (its name must be the step)", checkpoint.string());
  return std::stoll(name);
}

std::vector<int64_t> ParseSeedList(const std::string& text) {
  std::vector<int64_t> seeds;
  for (const std::string& item : core::SplitList(text)) {
    size_t used = 0;
    int64_t value = -1;
    try {
      value = std::stoll(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    RSD_CHECK(used == item.size() && !item.empty() && value >= 0,
              "--seeds '{}': '{}' is not a non-negative integer (write e.g. 0,1,2,3,4)", text, item);
    seeds.push_back(value);
  }
  return seeds;
}

}  // namespace rsd::agents
