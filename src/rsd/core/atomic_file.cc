#include "rsd/core/atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "rsd/core/error.h"

namespace fs = std::filesystem;

namespace rsd::core {
namespace {

fs::path TempSibling(const fs::path& path) {
  static std::atomic<int> counter{0};
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  return dir / fmt::format(".{}.tmp-{}-{}", path.filename().string(), getpid(), counter++);
}

// Temporaries of `path` left by writers that were killed (their process no longer exists). Removed
// before each new write of the same target, so a killed run, collection or evaluation leaves no
// half-written file behind once it is run again.
void RemoveStaleTemporaries(const fs::path& path) {
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  const std::string prefix = "." + path.filename().string() + ".tmp-";
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid <= 0 || pid == static_cast<long>(getpid())) continue;
    if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      std::error_code ignored;
      fs::remove_all(it->path(), ignored);
    }
  }
}

}  // namespace

void WriteAtomic(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  if (path.has_parent_path()) CreateDirectories(path.parent_path());
  // A device or pipe (`--out /dev/stdout`, `/dev/full`, a FIFO) cannot be replaced by a rename, and
  // must not be: renaming over /dev/full would swap the device for a plain file. Write through it.
  std::error_code status_ec;
  const fs::file_status status = fs::status(path, status_ec);
  if (!status_ec && fs::exists(status) && !fs::is_regular_file(status) && !fs::is_directory(status)) {
    write(path);
    return;
  }
  RemoveStaleTemporaries(path);
  const fs::path temp = TempSibling(path);
  try {
    write(temp);
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(temp, ignored);
    throw;
  }
  std::error_code ec;
  if (fs::is_directory(temp) && fs::exists(path)) {
    // rename() cannot replace a non-empty directory: move the old one aside first, then drop it.
    const fs::path old = TempSibling(path);
    fs::rename(path, old, ec);
    RSD_CHECK(!ec, "cannot replace {}: {}", path.string(), ec.message());
    fs::rename(temp, path, ec);
    RSD_CHECK(!ec, "cannot move {} to {}: {}", temp.string(), path.string(), ec.message());
    fs::remove_all(old, ec);
    return;
  }
  fs::rename(temp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove_all(temp, ignored);
    RSD_FAIL("cannot move {} to {}: {}", temp.string(), path.string(), ec.message());
  }
}

void WriteFileAtomic(const fs::path& path, std::string_view contents) {
  WriteAtomic(path, [&](const fs::path& temp) {
    errno = 0;
    std::ofstream out(temp, std::ios::binary);
    RSD_CHECK(out.good(), "cannot open {} for writing: {}; choose a writable output path", temp.string(),
              std::strerror(errno));
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    out.close();
    RSD_CHECK(!out.fail(), "writing {} failed: {}; free some disk space or choose another output path",
              path.string(), errno != 0 ? std::strerror(errno) : "write error");
  });
}

void CreateDirectories(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  RSD_CHECK(!ec, "cannot create directory {}: {}; choose an output path where you can write", dir.string(),
            ec.message());
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  RSD_CHECK(in.good(), "cannot read {}: no such file or not readable", path.string());
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

}  // namespace rsd::core
