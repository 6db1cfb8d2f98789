#include "rsd/core/machine.h"

#include "test_util.h"

namespace rsd::core {
namespace {

// Two processors of the Zen 2 VM this was written on: "model" is its own field, not a prefix of
// "model name", and only the first processor's values are used.
constexpr const char* kZen2 =
    "processor\t: 0\nvendor_id\t: AuthenticAMD\ncpu family\t: 23\nmodel\t\t: 49\n"
    "model name\t: AMD EPYC\nflags\t\t: fpu avx2 fma\n\n"
    "processor\t: 1\nvendor_id\t: AuthenticAMD\ncpu family\t: 23\nmodel\t\t: 49\nmodel name\t: AMD EPYC\n";

TEST(Machine, CpuModelNamesFamilyAndModel) {
  EXPECT_EQ(CpuModelFrom(kZen2), "AMD EPYC (family 23, model 49)");
  // Field order is not promised: a prefix match of "model" would read "model name" here.
  EXPECT_EQ(CpuModelFrom("model name\t: X\nmodel\t\t: 7\ncpu family\t: 6\n"), "X (family 6, model 7)");
}

TEST(Machine, CpuModelWithoutNumbersIsTheName) {
  EXPECT_EQ(CpuModelFrom("model name\t: Some CPU\n"), "Some CPU");
  EXPECT_EQ(CpuModelFrom("cpu family\t: 6\nmodel\t\t: 143\n"), "unknown (family 6, model 143)");
  EXPECT_EQ(CpuModelFrom(""), "unknown");
}

TEST(Machine, ThisMachineHasAName) { EXPECT_FALSE(CpuModel().empty()); }

}  // namespace
}  // namespace rsd::core
