// libFuzzer harness: reading a trained model (`model.json` + `model.pt`, ReadModelFile). Needs a
// real checkpoint to start from: RSD_FUZZ_CHECKPOINT names its folder (scripts/fuzz.sh makes one).
// Input: first byte even → the rest is model.json's text, beside the real model.pt; odd → the real
// model.json (its recorded size updated, its digest not) beside model.pt with byte patches (offset,
// value pairs from the input): the digest check must refuse every patched file before LibTorch's
// archive reader sees it (that reader segfaulted on one — found by this harness).
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fuzz_common.h"
#include "rsd/agents/rs_diffuser/model_file.h"
#include "rsd/agents/rs_diffuser/rs_diffuser.h"
#include "rsd/core/atomic_file.h"

namespace {

struct Seed {
  std::string json, weights;
};

const Seed& RealCheckpoint() {
  static const Seed seed = [] {
    const char* dir = std::getenv("RSD_FUZZ_CHECKPOINT");
    if (dir == nullptr) {
      std::fprintf(stderr, "set RSD_FUZZ_CHECKPOINT to a checkpoint folder (scripts/fuzz.sh does)\n");
      std::abort();
    }
    return Seed{rsd::core::ReadFile(std::filesystem::path(dir) / "model.json"),
                rsd::core::ReadFile(std::filesystem::path(dir) / "model.pt")};
  }();
  return seed;
}

void Write(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const Seed& seed = RealCheckpoint();
  const std::filesystem::path dir = rsd::fuzz::ScratchDir() / "checkpoint";
  std::filesystem::create_directories(dir);
  if (data[0] % 2 == 0) {
    Write(dir / "model.json", std::string(reinterpret_cast<const char*>(data + 1), size - 1));
    Write(dir / "model.pt", seed.weights);
  } else {
    std::string weights = seed.weights;
    for (size_t i = 1; i + 4 < size; i += 5) {  // 4 bytes of offset, 1 byte of value
      uint32_t offset;
      std::memcpy(&offset, data + i, sizeof offset);
      weights[offset % weights.size()] = static_cast<char>(data[i + 4]);
    }
    nlohmann::json meta = nlohmann::json::parse(seed.json);
    meta["files"]["model.pt"] = weights.size();
    Write(dir / "model.json", meta.dump());
    Write(dir / "model.pt", weights);
  }
  rsd::fuzz::ExpectOnlyRsdErrors([&] { rsd::agents::ReadModelFile(dir); });
  return 0;
}
