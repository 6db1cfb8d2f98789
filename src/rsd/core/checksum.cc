#include "rsd/core/checksum.h"

#include <cstdint>
#include <fstream>
#include <vector>

#include <fmt/format.h>

#include "rsd/core/error.h"

namespace rsd::core {

uint64_t Fnv1a64(const void* data, size_t size, uint64_t hash) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) {
    hash ^= bytes[i];
    hash *= 1099511628211ULL;  // FNV prime
  }
  return hash;
}

std::string FileDigest(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  RSD_CHECK(in.good(), "cannot read {} to check its digest", path.string());
  uint64_t hash = kFnvOffsetBasis;
  std::vector<char> buffer(1 << 16);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    hash = Fnv1a64(buffer.data(), static_cast<size_t>(in.gcount()), hash);
  }
  return fmt::format("fnv1a64:{:016x}", hash);
}

}  // namespace rsd::core
