#include "rsd/core/rng.h"

#include <cmath>

#include "test_util.h"

namespace rsd::core {
namespace {

TEST(Rng, SameSeedSameStream) {
  Rng a(42), b(42);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.NextU64(), b.NextU64());
}

TEST(Rng, StateRestoresStream) {
  Rng a(7);
  a.Normal();
  const auto state = a.State();
  const double next = a.Normal();
  Rng b(0);
  b.SetState(state);
  EXPECT_EQ(b.Normal(), next);
}

TEST(Rng, DerivedSeedsDiffer) {
  EXPECT_NE(DeriveSeed(1, "env", 0), DeriveSeed(1, "env", 1));
  EXPECT_NE(DeriveSeed(1, "env", 0), DeriveSeed(1, "data", 0));
  EXPECT_NE(DeriveSeed(1, "env", 0), DeriveSeed(2, "env", 0));
  EXPECT_EQ(DeriveSeed(3, "env", 5), DeriveSeed(3, "env", 5));
}

// Moments of 100k draws: the standard error of the mean is 1/sqrt(n) ≈ 0.0032, so ±0.016 is 5 SE;
// the variance's SE is sqrt(2/n) ≈ 0.0045, so ±0.025 is > 5 SE.
TEST(Rng, NormalAndUniformMoments) {
  Rng rng(123);
  const int n = 100000;
  double sum = 0, sq = 0, usum = 0;
  for (int i = 0; i < n; ++i) {
    const double z = rng.Normal();
    sum += z;
    sq += z * z;
    usum += rng.Uniform();
  }
  EXPECT_NEAR(sum / n, 0.0, 0.016);
  EXPECT_NEAR(sq / n, 1.0, 0.025);
  EXPECT_NEAR(usum / n, 0.5, 0.005);  // SE of a uniform mean: sqrt(1/12/n) ≈ 0.0009
}

TEST(Rng, UniformIntCoversRangeAndRejectsZero) {
  Rng rng(5);
  std::vector<int> hits(7, 0);
  for (int i = 0; i < 7000; ++i) hits[rng.UniformInt(7)]++;
  for (int h : hits) EXPECT_GT(h, 800);  // expected 1000, SD ≈ 29
  RSD_EXPECT_ERROR(rng.UniformInt(0), "positive range");
}

}  // namespace
}  // namespace rsd::core
