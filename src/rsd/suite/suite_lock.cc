#include "rsd/suite/suite_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include "rsd/core/atomic_file.h"
#include "rsd/core/error.h"

namespace rsd::suite {

SuiteLock::SuiteLock(const std::filesystem::path& out) {
  core::CreateDirectories(out);
  const std::filesystem::path path = out / "suite.lock";
  fd_ = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  RSD_CHECK(fd_ >= 0, "cannot open {}", path.string());
  if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    close(fd_);
    fd_ = -1;
    RSD_FAIL("another `rsd suite run` is working in {} (or an `rsd suite export` into it; it holds {}): wait for it "
             "or stop it first", out.string(), path.string());
  }
}

SuiteLock::~SuiteLock() {
  if (fd_ >= 0) close(fd_);
}

}  // namespace rsd::suite
