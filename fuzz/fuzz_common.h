// Shared by the libFuzzer harnesses: the one rule every harness applies — a reader of outside input
// may reject it only with rsd::Error (a clear message); any other exception, crash, hang or
// out-of-memory is a finding.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <typeinfo>

#include <unistd.h>

#include "rsd/core/error.h"

namespace rsd::fuzz {

// Runs `body`; rsd::Error is the accepted way to refuse an input, everything else aborts.
template <typename Body>
void ExpectOnlyRsdErrors(Body&& body) {
  try {
    body();
  } catch (const rsd::Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "not an rsd::Error (%s): %s\n", typeid(e).name(), e.what());
    std::abort();
  }
}

// A scratch folder per fuzzing process (libFuzzer runs one input at a time per process).
inline const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path p = std::filesystem::temp_directory_path() / ("rsd-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(p);
    return p;
  }();
  return dir;
}

}  // namespace rsd::fuzz
