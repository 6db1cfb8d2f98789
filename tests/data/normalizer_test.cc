#include "rsd/data/normalizer.h"

#include <torch/torch.h>

#include "test_util.h"

namespace rsd::data {
namespace {

TEST(Normalizer, FitsMeanAndStdAndInverts) {
  // Column 0: 1, 3 (mean 2, std 1); column 1 constant 5 → std set to 1 so it maps to 0.
  const Normalizer n = Normalizer::Fit({1, 5, 3, 5}, 2);
  EXPECT_FLOAT_EQ(n.mean()[0], 2.0F);
  EXPECT_FLOAT_EQ(n.std()[0], 1.0F);
  EXPECT_FLOAT_EQ(n.std()[1], 1.0F);
  const torch::Tensor x = torch::tensor({{1.0F, 5.0F}, {3.0F, 5.0F}});
  const torch::Tensor z = n.Normalize(x);
  EXPECT_TRUE(torch::allclose(z, torch::tensor({{-1.0F, 0.0F}, {1.0F, 0.0F}})));
  EXPECT_TRUE(torch::allclose(n.Unnormalize(z), x));
  const Normalizer back = Normalizer::FromTensor(n.ToTensor());
  EXPECT_EQ(back.mean(), n.mean());
  EXPECT_EQ(back.std(), n.std());
  RSD_EXPECT_ERROR(n.Normalize(torch::zeros({3})), "expects width 2");
}

}  // namespace
}  // namespace rsd::data
