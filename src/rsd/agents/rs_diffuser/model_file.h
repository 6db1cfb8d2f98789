// The on-disk form of a trained RsDiffuser: `model.pt` (LibTorch archive with planner, EMA planner,
// critic, inverse dynamics and normalizer) and `model.json` (task shape, return scale, model
// options, and the byte size of model.pt so a truncated copy is caught before LibTorch reads it).
//
//   rsd::agents::WriteModelFile(dir, agent);          // dir must exist (callers write it atomically)
//   rsd::agents::RsDiffuser again = rsd::agents::ReadModelFile(dir);
#pragma once

#include <nlohmann/json.hpp>

#include "rsd/core/error.h"
#include "rsd/nn/guard_torch_load.h"

#include <torch/nn/module.h>
#include <torch/serialize/input-archive.h>
#include <torch/serialize/output-archive.h>

#include <cstdint>
#include <filesystem>
#include <string>

namespace rsd::agents {

class RsDiffuser;

void WriteModelFile(const std::filesystem::path& dir, const RsDiffuser& model);
RsDiffuser ReadModelFile(const std::filesystem::path& dir);

// Checks that `dir/name` exists and has the byte size recorded for it; a clear error otherwise.
void CheckFileSize(const std::filesystem::path& dir, const std::string& name, uintmax_t expected);

// Checks `dir/name` against the digest `meta["digests"][name]` records (core/checksum.h); a file
// written before digests existed has none and is not checked.
void CheckFileDigest(const std::filesystem::path& dir, const std::string& name, const nlohmann::json& meta);

// Wraps a LibTorch load so a corrupt archive becomes an rsd::Error naming the file.
void LoadArchive(torch::serialize::InputArchive& archive, const std::filesystem::path& path);

// One module as a named sub-archive, and back; a missing or mismatched one is an rsd::Error
// naming `path` and the key.
void SaveModule(torch::serialize::OutputArchive& archive, const std::string& key, const torch::nn::Module& module);
void LoadModule(torch::serialize::InputArchive& archive, const std::string& key, torch::nn::Module& module,
                const std::filesystem::path& path);

}  // namespace rsd::agents
