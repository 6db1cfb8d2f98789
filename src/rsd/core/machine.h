// What a measurement ran on, for the JSON files that carry timings (`rsd bench`, suite cells):
// the CPU's model name and the vector-instruction features that decide which kernels run.
#pragma once

#include <string>
#include <vector>

namespace rsd::core {

// The first "model name" of /proc/cpuinfo ("unknown" without one), followed by its "cpu family"
// and "model" numbers where present: "AMD EPYC (family 23, model 49)".
std::string CpuModel();
// The same from the text of a cpuinfo file.
std::string CpuModelFrom(const std::string& cpuinfo);

// Of the features rsd's kernels (and OpenBLAS's) choose between — avx2, fma, avx512f, avx512bw,
// avx512vl, avx512_bf16, avx512_fp16, amx_tile, amx_bf16 — those this CPU reports, in that order.
std::vector<std::string> CpuVectorFeatures();

}  // namespace rsd::core
