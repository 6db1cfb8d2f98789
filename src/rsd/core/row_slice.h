// RowSlice: which rows of a global batch this process computes. Data-parallel training
// (rsd::distributed) splits one batch of B rows between W processes; each draws the random numbers
// of all B rows (so the streams stay those of a one-process run) and keeps only its own rows.
//
//   core::RowSlice slice{/*first=*/64, /*total=*/256};   // this rank holds rows 64.. of 256
//   at::Tensor t = torch::rand({slice.Rows(b)}, gen).narrow(0, slice.first, b);
#pragma once

#include <cstdint>

namespace rsd::core {

struct RowSlice {
  int64_t first = 0;  // index of this process's first row in the global batch
  int64_t total = 0;  // rows of the global batch; 0: this process holds the whole batch
  // Rows to draw random numbers for, when this process holds `local` rows.
  int64_t Rows(int64_t local) const { return total == 0 ? local : total; }
  // Where this process's rows start in such a draw.
  int64_t First() const { return total == 0 ? 0 : first; }
  // The slice of a batch in which every row is repeated n times, rows state-major (n draws per state).
  RowSlice Repeated(int64_t n) const { return {first * n, total * n}; }
};

}  // namespace rsd::core
