// Process-wide settings that decide how fast LibTorch runs on a CPU: thread counts and the
// allocator. Call ConfigureRuntime once before heavy tensor work (the CLI and the trainer do).
//
// Why the allocator: glibc serves every allocation above its mmap threshold (128 KiB at first)
// with a fresh mmap and returns it with munmap on free, so each activation tensor of a training
// step page-faults its memory in again; profiles of a small DiT step showed about a sixth of the
// time in the kernel's page-fault path. Raising the thresholds keeps freed blocks for reuse.
//
// Why OpenBLAS: Debian's libopenblas0-pthread keeps its own thread pool, which LibTorch's
// set_num_threads does not size; its idle threads spin on the other core. rsd sets both.
//
//   rsd::nn::ConfigureRuntime(/*threads=*/1);
#pragma once

#include <string>

namespace rsd::nn {

void ConfigureRuntime(int threads);

// The OpenBLAS kernel set doing the matrix products ("Haswell", "Cooperlake", …; "" when the
// BLAS is not OpenBLAS). OpenBLAS picks it from the CPU at load time unless OPENBLAS_CORETYPE
// names one; benchmarks report it because the choice moves sgemm speed by up to 1.5×.
std::string BlasKernelName();

}  // namespace rsd::nn
