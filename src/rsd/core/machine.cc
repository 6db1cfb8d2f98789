#include "rsd/core/machine.h"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace rsd::core {
namespace {

// The value of the first line of `cpuinfo` whose field name (before the colon, without the
// padding) is exactly `key` — so "model" does not match "model name" — or "".
std::string FieldOf(const std::string& cpuinfo, const std::string& key) {
  std::istringstream in(cpuinfo);
  for (std::string line; std::getline(in, line);) {
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string field = line.substr(0, colon);
    field.erase(field.find_last_not_of(" \t") + 1);  // npos + 1 = 0: all padding
    if (field != key) continue;
    const size_t value = line.find_first_not_of(" \t", colon + 1);
    return value == std::string::npos ? "" : line.substr(value);
  }
  return "";
}

std::string ProcCpuinfo() {
  std::ifstream in("/proc/cpuinfo");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string CpuInfoField(const std::string& key) { return FieldOf(ProcCpuinfo(), key); }

}  // namespace

std::string CpuModelFrom(const std::string& cpuinfo) {
  std::string model = FieldOf(cpuinfo, "model name");
  if (model.empty()) model = "unknown";
  // Virtual machines often report a bare "AMD EPYC": the family and model tell Zen 2 (23/49) from
  // Zen 3 (25/1), whose timings differ, so every JSON that carries a timing names them.
  const std::string family = FieldOf(cpuinfo, "cpu family"), number = FieldOf(cpuinfo, "model");
  if (!family.empty() && !number.empty()) model += " (family " + family + ", model " + number + ")";
  return model;
}

std::string CpuModel() { return CpuModelFrom(ProcCpuinfo()); }

std::vector<std::string> CpuVectorFeatures() {
  std::istringstream flags(CpuInfoField("flags"));
  std::vector<std::string> present;
  for (std::string flag; flags >> flag;) present.push_back(flag);
  std::vector<std::string> out;
  for (const char* wanted : {"avx2", "fma", "avx512f", "avx512bw", "avx512vl", "avx512_bf16", "avx512_fp16",
                             "amx_tile", "amx_bf16"}) {
    if (std::find(present.begin(), present.end(), wanted) != present.end()) out.emplace_back(wanted);
  }
  return out;
}

}  // namespace rsd::core
