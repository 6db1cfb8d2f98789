// Random draws for the rows of a global batch this process holds (core/row_slice.h). Data-parallel
// training splits one batch between processes; each draws the numbers of all rows from the shared
// seeded stream and keeps its own, so every process's generator advances exactly as a one-process
// run's does and the split run takes the one-process run's steps. With an empty RowSlice (one
// process) these are plain torch::randn / rand / randint of the local shape, bit for bit.
//
//   at::Tensor noise = nn::RandnRows({b, act_dim}, generator, batch.rows);   // [b, act_dim]
#pragma once

#include <ATen/core/Generator.h>
#include <ATen/core/Tensor.h>
#include <c10/core/TensorOptions.h>

#include <cstdint>

#include "rsd/core/row_slice.h"

namespace rsd::nn {

// N(0, 1) of shape `local` (dim 0: this process's rows).
at::Tensor RandnRows(at::IntArrayRef local, at::Generator& generator, const core::RowSlice& rows,
                     const at::TensorOptions& options = at::kFloat);
// U[0, 1) of shape `local`.
at::Tensor RandRows(at::IntArrayRef local, at::Generator& generator, const core::RowSlice& rows,
                    const at::TensorOptions& options = at::kFloat);
// Integers in [low, high), one per row: [local_rows].
at::Tensor RandintRows(int64_t low, int64_t high, int64_t local_rows, at::Generator& generator,
                       const core::RowSlice& rows);

}  // namespace rsd::nn
