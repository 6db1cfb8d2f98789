#include "rsd/core/checksum.h"

#include <cstdint>
#include <fstream>
#include <vector>

#include <fmt/format.h>

#include "rsd/core/error.h"

namespace rsd::core {

std::string FileDigest(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  RSD_CHECK(in.good(), "cannot read {} to check its digest", path.string());
  uint64_t hash = 1469598103934665603ULL;  // FNV-1a 64 offset basis
  std::vector<char> buffer(1 << 16);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const std::streamsize n = in.gcount();
    for (std::streamsize i = 0; i < n; ++i) {
      hash ^= static_cast<unsigned char>(buffer[static_cast<size_t>(i)]);
      hash *= 1099511628211ULL;  // FNV prime
    }
  }
  return fmt::format("fnv1a64:{:016x}", hash);
}

}  // namespace rsd::core
