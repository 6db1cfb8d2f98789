// libFuzzer harness: the action CSV (`rsd env replay --actions`) and plan CSV (`rsd plan --score`)
// readers. Input: one byte for the widths, then the CSV text.
#include <string>

#include "fuzz_common.h"
#include "rsd/core/csv_tables.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const int dim = 1 + data[0] % 8;
  const int frames = 1 + (data[0] / 8) % 8;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  rsd::fuzz::ExpectOnlyRsdErrors([&] { rsd::core::ParseActionRows(text, dim, "actions.csv", "fuzz-env"); });
  rsd::fuzz::ExpectOnlyRsdErrors([&] {
    const rsd::core::PlanTable table = rsd::core::ParsePlanCsv(text, frames, dim, "plans.csv");
    if (table.values.size() != static_cast<size_t>(table.plans * table.frames * table.dim)) std::abort();
  });
  return 0;
}
