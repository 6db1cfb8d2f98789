// GradientAverager: after each rank's backward pass, replaces every gradient by its weighted
// average over ranks, so that W ranks with B/W rows each take the step one process takes with B.
//
// Parameters come in groups, each with its own per-rank weight: a loss that is a plain mean over
// rows weighs every rank equally (w = 1), while a masked mean (the inverse dynamics' mean over rows
// that have a successor) weighs a rank by its count, because Σ_r c_r ∇(S_r / c_r) / Σ_r c_r = ∇(Σ_r S_r) / C
// is the gradient of the global masked mean. The weights and any scalars to be summed (the losses
// for the log) travel in the same buffers as the gradients: one collective call per bucket, all
// buckets in flight together.
//
//   GradientAverager sync(group, /*bucket_mb=*/4);
//   int planner = sync.AddGroup(model.planner()->parameters());
//   …  loss.backward();
//   std::vector<double> sums = sync.Average({1.0}, {local_loss});   // grads averaged; sums[0] = Σ losses
#pragma once

#include <ATen/core/Tensor.h>

#include <vector>

#include "rsd/distributed/process_group.h"

namespace rsd::distributed {

class GradientAverager {
 public:
  GradientAverager(ProcessGroup& group, double bucket_mb);

  // Registers parameters whose gradients share one per-rank weight; returns the group's index.
  // same_graph: every rank runs the same graph through them, so a parameter without a gradient here
  // has none anywhere and keeps none after the average (an optimizer then skips it, as it would in
  // one process); otherwise a missing gradient becomes the average of the others.
  int AddGroup(std::vector<at::Tensor> parameters, bool same_graph = false);

  // grad ← Σ_r w_r grad_r / Σ_r w_r for every group g (weights[g] is this rank's w_r; a group whose
  // weights sum to 0 gets zero gradients). Missing gradients count as zeros. Returns `scalars`
  // summed over ranks.
  std::vector<double> Average(const std::vector<double>& weights, const std::vector<double>& scalars);

  int64_t parameters() const { return elements_; }

 private:
  ProcessGroup& group_;
  int64_t bucket_elements_;
  std::vector<std::vector<at::Tensor>> groups_;
  std::vector<bool> same_graph_;  // per group (AddGroup)
  int64_t elements_ = 0;
  at::Tensor flat_;  // the send/receive buffer, allocated once (Average runs every step)
};

}  // namespace rsd::distributed
