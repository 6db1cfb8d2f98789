// Splitting a pass over independent units (rows, plans, 32-column panels) into bands, one per
// intra-op thread (LibTorch's OpenMP pool, sized by nn::ConfigureRuntime), when the pass is large
// enough to pay for waking the threads. Every unit is computed exactly as one thread computes it,
// so results carry the same bits at any thread count.
//
//   ForBands(rows, ProductFlops(rows, k, n), [&](int64_t first, int64_t count) { … });  // products
//   ForRows(rows, width, [&](int64_t begin, int64_t end) { … });                       // elementwise
//   SideBySide([&] { planner_step(); }, [&] { critic_step(); });                        // two tasks
//   ForEachTask(groups, [&](int64_t g) { group_step(g); });                             // n tasks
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

// task(i) for i in [0, tasks), one intra-op thread each when the pool has that many threads and
// this is not already a parallel region (fewer threads: the pool's split; inside a parallel region:
// in order on this thread). The tasks must not write anything another reads (a training step's
// planner and critic: disjoint parameters, the noise drawn before; or row groups of one batch, each
// with its own generator and gradients). Inside them ForBands and ForRows stay on their own thread (a
// parallel region does not nest), and so do LibTorch's operations. Autograd's grad mode is
// thread-local and the pool does not carry it, so each task runs under the caller's. An exception in
// any reaches the caller (after all have ended).
template <typename Task>
void ForEachTask(int64_t tasks, const Task& task) {
  const bool grad_enabled = c10::GradMode::is_enabled();
  at::parallel_for(0, tasks, 1, [&](int64_t begin, int64_t end) {
    c10::AutoGradMode grad_mode(grad_enabled);
    for (int64_t i = begin; i < end; ++i) task(i);
  });
}

// first() and second() as two tasks of ForEachTask.
template <typename First, typename Second>
void SideBySide(const First& first, const Second& second) {
  ForEachTask(2, [&](int64_t i) {
    if (i == 0) {
      first();
    } else {
      second();
    }
  });
}

}  // namespace rsd::nn
