#include "rsd/agents/checkpoint_layout.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <string>

#include "rsd/core/atomic_file.h"
#include "rsd/core/error.h"

namespace fs = std::filesystem;

namespace rsd::agents {

namespace {
std::string FolderName(int64_t step) { return fmt::format("{:08d}", step); }
}  // namespace

fs::path CheckpointDir(const fs::path& run_dir, int64_t step) {
  return run_dir / "checkpoints" / FolderName(step);
}

void MarkLatestCheckpoint(const fs::path& run_dir, int64_t step) {
  core::WriteFileAtomic(run_dir / "checkpoints" / "latest", FolderName(step) + "\n");
}

bool HasCheckpoint(const fs::path& run_dir) { return fs::exists(run_dir / "checkpoints" / "latest"); }

fs::path LatestCheckpoint(const fs::path& run_dir) {
  const fs::path latest = run_dir / "checkpoints" / "latest";
  RSD_CHECK(fs::exists(latest), "{} has no checkpoints yet (no checkpoints/latest); train it first",
            run_dir.string());
  std::string name = core::ReadFile(latest);
  while (!name.empty() && (name.back() == '\n' || name.back() == ' ')) name.pop_back();
  return run_dir / "checkpoints" / name;
}

std::vector<int64_t> CheckpointSteps(const fs::path& run_dir) {
  std::vector<int64_t> steps;
  if (!fs::is_directory(run_dir / "checkpoints")) return steps;
  for (const auto& entry : fs::directory_iterator(run_dir / "checkpoints")) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && !name.empty() &&
        std::all_of(name.begin(), name.end(), [](unsigned char c) { return std::isdigit(c) != 0; })) {
      steps.push_back(std::stoll(name));
    }
  }
  std::sort(steps.begin(), steps.end());
  return steps;
}

}  // namespace rsd::agents
