// ProcessGroup: this process's place in a data-parallel job, on PyTorch's own distributed runtime
// (c10d: a TCPStore rendezvous hosted by rank 0, collectives by ProcessGroupGloo — what PyTorch's
// DDP runs on CPUs). rsd adds the checks and the errors: every collective waits at most
// `timeout_s`, and a rank that died, stalled or never came turns into an rsd::Error that says so
// instead of a hang.
//
//   DistributedOptions o;  o.world_size = 2;  o.rank = 1;  o.master_port = 29500;
//   std::unique_ptr<ProcessGroup> group = ProcessGroup::Join(o);
//   group->CheckAgree("dataset digest", digest);      // every rank holds the same value, or an error
//   std::vector<at::Tensor> parts = {grad};  group->SumInPlace(parts);
#pragma once

#include <ATen/core/Tensor.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace rsd::distributed {

struct DistributedOptions {
  int world_size = 1;
  int rank = 0;
  std::string master_addr = "127.0.0.1";  // where rank 0 listens (its TCPStore)
  int master_port = 29500;
  double timeout_s = 300;  // longest wait in the rendezvous or in one collective
  bool active() const { return world_size > 1; }
};

// Range checks with errors that name the flag to change.
void CheckDistributedOptions(const DistributedOptions& options);

// Whether this build has the Gloo backend (Debian's libgloo-dev headers at build time).
bool DistributedAvailable();

class ProcessGroup {
 public:
  // Joins the job: waits (up to timeout_s) until all world_size ranks have reached the rendezvous.
  static std::unique_ptr<ProcessGroup> Join(const DistributedOptions& options);
  virtual ~ProcessGroup() = default;

  virtual int rank() const = 0;
  virtual int world_size() const = 0;
  // Sums every tensor element-wise across ranks, in place. All are sent before any is awaited
  // (buckets in flight together). Tensors must be contiguous, CPU, float32/float64/int64, and of
  // the same shapes on every rank.
  virtual void SumInPlace(std::vector<at::Tensor>& tensors) = 0;
  // Fails, naming `what` and the range seen, unless every rank passes the same value.
  virtual void CheckAgree(const std::string& what, int64_t value) = 0;
  // Waits until every rank arrives.
  virtual void Barrier() = 0;
  // Wall seconds spent inside collectives so far (communication and waiting for slower ranks).
  virtual double comm_seconds() const = 0;
};

}  // namespace rsd::distributed
