// Splitting a pass over independent units (rows, plans, 32-column panels) into bands, one per
// intra-op thread (LibTorch's OpenMP pool, sized by nn::ConfigureRuntime), when the pass is large
// enough to pay for waking the threads. Every unit is computed exactly as one thread computes it,
// so results carry the same bits at any thread count.
//
//   ForBands(rows, ProductFlops(rows, k, n), [&](int64_t first, int64_t count) { … });  // products
//   ForRows(rows, width, [&](int64_t begin, int64_t end) { … });                       // elementwise
//   SideBySide([&] { planner_step(); }, [&] { critic_step(); });                        // two tasks
#pragma once

#include <ATen/Parallel.h>
#include <c10/core/GradMode.h>

#include <algorithm>
#include <cstdint>

namespace rsd::nn {

// Multiply-adds ×2 of an [m, k]·[k, n] product: the work ForBands weighs.
inline double ProductFlops(int64_t m, int64_t k, int64_t n) {
  return 2.0 * static_cast<double>(m) * static_cast<double>(k) * static_cast<double>(n);
}

// f(first, count) over disjoint bands of `units`, one band per thread, when the work (`flops`)
// gives every band at least ~4 MFLOP (tens of microseconds, well over the pool's wake-up);
// otherwise f(0, units) on this thread. Inside a parallel region, always the latter.
template <typename F>
void ForBands(int64_t units, double flops, const F& f) {
  constexpr double kMinTaskFlops = 4e6;
  const int64_t tasks = at::in_parallel_region() || units <= 1
                            ? 1
                            : std::min<int64_t>({at::get_num_threads(), units,
                                                 static_cast<int64_t>(flops / kMinTaskFlops)});
  if (tasks <= 1) {
    f(int64_t{0}, units);
    return;
  }
  const int64_t per_task = (units + tasks - 1) / tasks;
  at::parallel_for(0, tasks, 1, [&](int64_t begin, int64_t end) {
    for (int64_t t = begin; t < end; ++t) {
      const int64_t first = t * per_task, count = std::min(units, first + per_task) - first;
      if (count > 0) f(first, count);
    }
  });
}

// f(begin, end) over bands of `rows` rows of `width` floats each, split only when every band
// holds at least ATen's grain (32,768 floats): memory-bound passes (LayerNorm, GELU, the adaLN
// modulation, attention per plan) of a 50-plan decision split, a 1-plan decision's stay whole.
template <typename F>
void ForRows(int64_t rows, int64_t width, const F& f) {
  constexpr int64_t kGrainFloats = 32768;  // ATen's own grain for elementwise loops (GRAIN_SIZE)
  const int64_t grain = std::max<int64_t>(1, kGrainFloats / std::max<int64_t>(width, 1));
  at::parallel_for(0, rows, grain, f);
}

// first() and second() at the same time, one intra-op thread each, when the pool has two or more
// threads and this is not already a parallel region; otherwise first() then second() on this thread.
// The two must not write anything the other reads (a training step's planner and critic: disjoint
// parameters, the noise drawn before). Inside them ForBands and ForRows stay on their own thread (a
// parallel region does not nest), and so do LibTorch's operations. Autograd's grad mode is
// thread-local and the pool does not carry it, so each task runs under the caller's. An exception in
// either reaches the caller (after both have ended).
template <typename First, typename Second>
void SideBySide(const First& first, const Second& second) {
  const bool grad_enabled = c10::GradMode::is_enabled();
  at::parallel_for(0, 2, 1, [&](int64_t begin, int64_t end) {
    c10::AutoGradMode grad_mode(grad_enabled);
    for (int64_t task = begin; task < end; ++task) {
      if (task == 0) {
        first();
      } else {
        second();
      }
    }
  });
}

}  // namespace rsd::nn
