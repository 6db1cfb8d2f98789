// File digests for checkpoints: model.json and agent.json record the FNV-1a 64-bit digest of the
// weights file beside them, checked before LibTorch reads it. A flipped or overwritten byte is then
// an rsd::Error naming the file, not input for LibTorch's archive parser, which can crash on
// damaged archives (fuzz_model_file found a segfault in its TorchScript type parser). FNV-1a
// detects corruption, not tampering: it is not a cryptographic hash.
//
//   std::string d = rsd::core::FileDigest("runs/pm/seed_0/checkpoints/00001000/model.pt");  // "fnv1a64:…"
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

namespace rsd::core {

std::string FileDigest(const std::filesystem::path& path);

constexpr uint64_t kFnvOffsetBasis = 1469598103934665603ULL;
// FNV-1a 64 over `size` bytes, continuing from `hash` (chain calls to digest several buffers).
uint64_t Fnv1a64(const void* data, size_t size, uint64_t hash = kFnvOffsetBasis);

}  // namespace rsd::core
