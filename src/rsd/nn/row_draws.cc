#include "rsd/nn/row_draws.h"

#include <torch/torch.h>

#include <vector>

#include "rsd/core/error.h"

namespace rsd::nn {
namespace {

// The global shape to draw: dim 0 widened to the whole batch.
std::vector<int64_t> DrawnShape(at::IntArrayRef local, const core::RowSlice& rows) {
  RSD_CHECK(!local.empty(), "a per-row draw needs a batch dimension");
  std::vector<int64_t> shape(local.begin(), local.end());
  shape[0] = rows.Rows(local[0]);
  RSD_CHECK(rows.First() + local[0] <= shape[0], "row slice [{}, {}) lies outside its global batch of {}",
            rows.First(), rows.First() + local[0], shape[0]);
  return shape;
}

at::Tensor Keep(const at::Tensor& drawn, int64_t local_rows, const core::RowSlice& rows) {
  return rows.total == 0 ? drawn : drawn.narrow(0, rows.First(), local_rows);
}

}  // namespace

at::Tensor RandnRows(at::IntArrayRef local, at::Generator& generator, const core::RowSlice& rows,
                     const at::TensorOptions& options) {
  return Keep(torch::randn(DrawnShape(local, rows), generator, options), local[0], rows);
}

at::Tensor RandRows(at::IntArrayRef local, at::Generator& generator, const core::RowSlice& rows,
                    const at::TensorOptions& options) {
  return Keep(torch::rand(DrawnShape(local, rows), generator, options), local[0], rows);
}

at::Tensor RandintRows(int64_t low, int64_t high, int64_t local_rows, at::Generator& generator,
                       const core::RowSlice& rows) {
  return Keep(torch::randint(low, high, DrawnShape({local_rows}, rows), generator, torch::kInt64), local_rows, rows);
}

}  // namespace rsd::nn
