#include "rsd/core/error.h"

#include <cstring>

namespace rsd {
namespace {

// Keeps the path short: "src/rsd/data/hdf5_io.cc" rather than the absolute build path.
const char* ShortPath(const char* file) {
  const char* src = std::strstr(file, "src/rsd/");
  return src != nullptr ? src : file;
}

}  // namespace

Error::Error(const std::string& message, const char* file, int line)
    : std::runtime_error(fmt::format("{} [{}:{}]", message, ShortPath(file), line)),
      message_(message) {}

namespace core::internal {
void ThrowError(const char* file, int line, const std::string& message) {
  throw Error(message, file, line);
}
}  // namespace core::internal

}  // namespace rsd
