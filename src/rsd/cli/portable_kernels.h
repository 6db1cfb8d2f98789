// Datasets that carry the same bits on every x86-64 machine the team meets (AMD Zen, Intel Xeon).
//
// `rsd collect` trains or rolls out a behaviour policy whose floating-point sums depend on the
// kernels the CPU picks: OpenBLAS's per-CPU sgemm (SkylakeX on an AVX-512 Xeon, Zen or Haswell on
// an AVX2 EPYC), LibTorch's vector width (AVX-512 or AVX2) and rsd's own training tiles (AVX-512
// only). A last-bit difference in one action changes the trajectory after it, so the same command
// wrote a different file on each machine (docs/results/baselines_cpu.md, session 23), and results
// from two sessions could not share a dataset. So `rsd collect` runs on one kernel set every AVX2
// CPU has: OpenBLAS's Haswell kernels, LibTorch's AVX2 kernels and rsd's BLAS products. OpenBLAS
// reads its choice only when it is loaded, so the process restarts itself once with the three
// settings in its environment. `--native-kernels` keeps the CPU's own (faster, machine-specific).
//
//   int main(int argc, char** argv) { rsd::cli::RestartOnPortableKernelsIfCollecting(argc, argv); … }
#pragma once

#include <string>

namespace rsd::cli {

// For `rsd collect` without --native-kernels, on a CPU with AVX2 and FMA: returns only in the
// restarted process (or when the restart fails, with a warning). Every other command returns at
// once. A CPU without AVX2 + FMA keeps its native kernels, with a warning that its data will differ.
void RestartOnPortableKernelsIfCollecting(int argc, char** argv);

// What a dataset's metadata records: "portable (…)" in the restarted process, else "native (…)".
std::string CollectKernelsDescription();

}  // namespace rsd::cli
