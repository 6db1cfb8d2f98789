// Atomic file and directory writes: a crash or kill never leaves a half-written artifact.
//
// Everything rsd persists (datasets, checkpoints, configs, reports) is first written under a
// temporary name in the same directory and then renamed over the target, which POSIX makes atomic.
//
//   rsd::core::WriteFileAtomic("runs/a/config.toml", text);
//   rsd::core::WriteAtomic("data/pm.h5", [&](const std::filesystem::path& tmp) { SaveHdf5(tmp); });
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace rsd::core {

// Calls write(temp_path) and renames temp_path to `path` once write returns. If write throws, the
// temporary is removed, the target is left as it was, and the exception propagates. Works for
// files and for directories (a directory target that already exists is replaced as a whole).
void WriteAtomic(const std::filesystem::path& path,
                 const std::function<void(const std::filesystem::path& temp_path)>& write);

// Writes `contents` to `path` atomically.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view contents);

// Creates `dir` and its parents; failure (read-only file system, permissions, a file in the way)
// is an rsd::Error naming the folder, the reason and what to do.
void CreateDirectories(const std::filesystem::path& dir);

// Reads a whole file; a missing or unreadable file is an rsd::Error naming it.
std::string ReadFile(const std::filesystem::path& path);

}  // namespace rsd::core
