// The lock that keeps two writers off one suite results folder: `rsd suite run` holds it while it
// runs, `rsd suite export` while it copies cells into a folder.
#pragma once

#include <filesystem>

namespace rsd::suite {

// Holds an exclusive lock on <out>/suite.lock while alive (creating `out` if needed); a second
// holder gets an rsd::Error that says who holds it and what to do.
class SuiteLock {
 public:
  explicit SuiteLock(const std::filesystem::path& out);
  ~SuiteLock();
  SuiteLock(const SuiteLock&) = delete;
  SuiteLock& operator=(const SuiteLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace rsd::suite
