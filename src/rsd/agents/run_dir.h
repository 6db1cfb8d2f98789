// Run directories: runs/<name>/config.toml (the resolved config) and one subdirectory per training
// seed, runs/<name>/seed_<s>/ (checkpoints/, train_log.csv).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace rsd::agents {

std::filesystem::path SeedDir(const std::filesystem::path& run, int64_t seed);
// The seeds trained under `run`, ascending; an error naming the directory if there are none.
std::vector<int64_t> TrainedSeeds(const std::filesystem::path& run);
// A seed's checkpoint: checkpoints/latest when `step` is 0, else checkpoints/<step as 8 digits>;
// an error listing the steps it does have when there is none at `step`.
std::filesystem::path SeedCheckpoint(const std::filesystem::path& run, int64_t seed, int64_t step);
// The training step a checkpoint folder holds (its name).
int64_t CheckpointStep(const std::filesystem::path& checkpoint);
// Parses "0,1,2" into seeds; an error naming the bad entry.
std::vector<int64_t> ParseSeedList(const std::string& text);

}  // namespace rsd::agents
