#include "rsd/cli/portable_kernels.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "rsd/nn/runtime.h"

namespace rsd::cli {
namespace {

// Set in the restarted process, so that it does not restart again.
constexpr const char* kMarker = "RSD_PORTABLE_KERNELS";

// Whether the subcommand is `collect` (the first argument that is neither an option nor the value
// of main()'s -v / --verbosity) and --native-kernels is absent.
bool Collecting(int argc, char** argv) {
  int i = 1;
  for (; i < argc && argv[i][0] == '-'; ++i) {
    if (std::strcmp(argv[i], "-v") == 0 || std::strcmp(argv[i], "--verbosity") == 0) ++i;  // its value
  }
  if (i >= argc || std::strcmp(argv[i], "collect") != 0) return false;
  for (++i; i < argc; ++i) {
    if (std::strcmp(argv[i], "--native-kernels") == 0) return false;
  }
  return true;
}

}  // namespace

void RestartOnPortableKernelsIfCollecting(int argc, char** argv) {
  if (!Collecting(argc, argv) || std::getenv(kMarker) != nullptr) return;
  __builtin_cpu_init();
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) {
    std::fprintf(stderr,
                 "warning: this CPU lacks AVX2 + FMA, so the behaviour policy runs on its native kernels and the "
                 "dataset will differ in its bits from one collected on an AVX2 machine\n");
    return;
  }
  setenv("OPENBLAS_CORETYPE", "Haswell", 1);  // read by OpenBLAS when it is loaded
  setenv("ATEN_CPU_CAPABILITY", "avx2", 1);   // read by LibTorch at its first vectorised operation
  setenv("RSD_KERNELS", "blas", 1);           // rsd's products (nn/packed_linear.h)
  setenv(kMarker, "1", 1);
  execv("/proc/self/exe", argv);
  std::fprintf(stderr, "warning: could not restart rsd on portable kernels (%s); collecting on this CPU's own\n",
               std::strerror(errno));
  unsetenv(kMarker);
}

std::string CollectKernelsDescription() {
  const std::string blas = nn::BlasKernelName();
  if (std::getenv(kMarker) != nullptr) {
    return fmt::format("portable (OpenBLAS {}, LibTorch avx2, rsd blas)", blas.empty() ? "?" : blas);
  }
  return fmt::format("native (OpenBLAS {})", blas.empty() ? "?" : blas);
}

}  // namespace rsd::cli
