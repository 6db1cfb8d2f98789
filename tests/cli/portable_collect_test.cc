// `rsd collect` writes the same data whatever kernels the machine would pick (cli/portable_kernels.h):
// it restarts itself on OpenBLAS's Haswell kernels, LibTorch's AVX2 kernels and rsd's BLAS products,
// so a dataset made on an AMD EPYC and one made on an Intel Xeon are the same file and results from
// sessions on different machines share their data.
//
// Properties:
//   - the dataset collected under an environment that asks for other kernels (OpenBLAS's SSE3
//     "Prescott" set, LibTorch's scalar code) has every array equal to the plain one's, and its
//     metadata names the portable kernels (that run also puts a global option, -v 1, before
//     `collect`, as a user may);
//   - the test can tell: with --native-kernels those settings do reach the behaviour SAC, and its
//     data differ (SSE3 products round a·b + c twice where the FMA kernels round once).
#include <cstdlib>
#include <filesystem>
#include <string>

#include "cli/rsd_process.h"
#include "rsd/core/atomic_file.h"
#include "rsd/data/dataset_io.h"
#include "test_util.h"

namespace rsd {
namespace {

namespace fs = std::filesystem;
using testing::RunToEnd;

bool SameArrays(const data::OfflineDataset& a, const data::OfflineDataset& b) {
  return a.observations == b.observations && a.actions == b.actions && a.rewards == b.rewards &&
         a.terminals == b.terminals && a.timeouts == b.timeouts && a.next_observations == b.next_observations &&
         a.infos == b.infos;
}

class PortableCollect : public ::testing::Test {
 protected:
  // The tiny recipe of CollectTinyPointMass, to `name`.h5; with `other_kernels`, under an
  // environment that asks OpenBLAS and LibTorch for other kernels.
  fs::path Collect(const std::string& name, bool other_kernels, const std::string& extra = "") {
    const std::string global = other_kernels ? "-v 1 " : "";
    if (other_kernels) {
      setenv("OPENBLAS_CORETYPE", "Prescott", 1);
      setenv("ATEN_CPU_CAPABILITY", "default", 1);
    }
    const fs::path out = dir_.path() / (name + ".h5");
    const fs::path log = dir_.path() / (name + ".log");
    const int code = RunToEnd(global + "collect --env risky-pointmass --out " + out.string() +
                                  " --set collect.total_steps=400 --set collect.random_steps=200 --set sac.hidden=32"
                                  " --set sac.batch=32 " + extra,
                              log);
    unsetenv("OPENBLAS_CORETYPE");
    unsetenv("ATEN_CPU_CAPABILITY");
    EXPECT_EQ(code, 0) << core::ReadFile(log);
    return out;
  }
  testing::TempDir dir_;
};

TEST_F(PortableCollect, SameDataWhateverKernelsTheMachineWouldPick) {
  __builtin_cpu_init();
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) {
    GTEST_SKIP() << "the portable kernels need AVX2 + FMA";
  }
  const data::OfflineDataset plain = data::LoadD4rl(Collect("plain", false));
  const data::OfflineDataset other = data::LoadD4rl(Collect("other", true));
  EXPECT_TRUE(SameArrays(plain, other)) << "rsd collect wrote different data under other kernel settings";
  ASSERT_EQ(plain.metadata.count("collect_kernels"), 1U);
  EXPECT_EQ(plain.metadata.at("collect_kernels").rfind("portable (OpenBLAS Haswell", 0), 0U)
      << plain.metadata.at("collect_kernels");

  const data::OfflineDataset native = data::LoadD4rl(Collect("native", true, "--native-kernels"));
  EXPECT_EQ(native.metadata.at("collect_kernels").rfind("native (OpenBLAS Prescott", 0), 0U)
      << native.metadata.at("collect_kernels");
  EXPECT_FALSE(SameArrays(plain, native)) << "the SSE3 kernels gave the FMA kernels' bits: this test cannot tell";
}

}  // namespace
}  // namespace rsd
