#pragma once
// Where a trainer keeps its checkpoints, shared by RS-Diffuser's trainer, the offline baselines'
// trainer and the CLI that reads them back:
//   <run_dir>/checkpoints/<step, 8 digits>/   one folder per saved step (written atomically)
//   <run_dir>/checkpoints/latest              the newest folder's name, rewritten after each save
// Eight digits keep `ls` in step order up to 99,999,999 steps.

#include <cstdint>
#include <filesystem>
#include <vector>

namespace rsd::agents {

// The folder a checkpoint of `step` lives in (it may not exist yet).
std::filesystem::path CheckpointDir(const std::filesystem::path& run_dir, int64_t step);

// Points checkpoints/latest at `step`'s folder; called after that folder is complete.
void MarkLatestCheckpoint(const std::filesystem::path& run_dir, int64_t step);

// Whether the run has saved at least one checkpoint (checkpoints/latest exists).
bool HasCheckpoint(const std::filesystem::path& run_dir);

// The newest checkpoint folder (from checkpoints/latest); an error if there is none.
std::filesystem::path LatestCheckpoint(const std::filesystem::path& run_dir);

// The steps of every checkpoint folder present, ascending (empty when there is none).
std::vector<int64_t> CheckpointSteps(const std::filesystem::path& run_dir);

}  // namespace rsd::agents
