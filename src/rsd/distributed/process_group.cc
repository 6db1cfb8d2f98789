#include "rsd/distributed/process_group.h"

#include <torch/torch.h>

#include <chrono>
#include <csignal>
#include <cstdlib>

#include "rsd/core/error.h"

#ifdef RSD_HAVE_GLOO
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#endif

namespace rsd::distributed {

void CheckDistributedOptions(const DistributedOptions& o) {
  RSD_CHECK(o.world_size >= 1, "--world-size must be at least 1, got {}", o.world_size);
  RSD_CHECK(o.rank >= 0 && o.rank < o.world_size, "--rank must lie in [0, --world-size = {}), got {}", o.world_size,
            o.rank);
  RSD_CHECK(o.master_port >= 1 && o.master_port <= 65535, "--master-port must lie in [1, 65535], got {}",
            o.master_port);
  RSD_CHECK(!o.master_addr.empty(), "--master-addr is empty; give rank 0's host name or address");
  RSD_CHECK(o.timeout_s > 0, "--dist-timeout must be positive (seconds), got {}", o.timeout_s);
}

#ifdef RSD_HAVE_GLOO

bool DistributedAvailable() { return true; }

namespace {

using Clock = std::chrono::steady_clock;

class GlooProcessGroup : public ProcessGroup {
 public:
  explicit GlooProcessGroup(const DistributedOptions& o) : options_(o) {
    const auto timeout = std::chrono::milliseconds(static_cast<int64_t>(o.timeout_s * 1000.0));
    try {
      c10d::TCPStoreOptions store_options;
      store_options.port = static_cast<uint16_t>(o.master_port);
      store_options.isServer = o.rank == 0;
      store_options.numWorkers = o.world_size;
      store_options.waitWorkers = true;
      store_options.timeout = timeout;
      store_ = c10::make_intrusive<c10d::TCPStore>(o.master_addr, store_options);
      auto gloo = c10d::ProcessGroupGloo::Options::create();
      gloo->timeout = timeout;
      gloo->threads = 1;  // the trainer's own threads do the compute; one to move the bytes
      gloo->devices.push_back(Device(o));
      group_ = c10::make_intrusive<c10d::ProcessGroupGloo>(store_, o.rank, o.world_size, gloo);
    } catch (const std::exception& e) {
      RSD_FAIL("rank {} of {}: could not join the job at {}:{} within --dist-timeout ({} s): {}. Start every rank "
               "with the same --master-addr, --master-port and --world-size; rank 0 must be reachable there",
               o.rank, o.world_size, o.master_addr, o.master_port, o.timeout_s, Short(e.what()));
    }
  }

  int rank() const override { return options_.rank; }
  int world_size() const override { return options_.world_size; }
  double comm_seconds() const override { return comm_seconds_; }

  void SumInPlace(std::vector<at::Tensor>& tensors) override {
    const auto start = Clock::now();
    Guarded("a gradient all-reduce", [&] {
      std::vector<c10::intrusive_ptr<c10d::Work>> works;
      works.reserve(tensors.size());
      for (at::Tensor& t : tensors) {
        std::vector<at::Tensor> one = {t};
        works.push_back(group_->allreduce(one));
      }
      for (auto& w : works) w->wait();
    });
    comm_seconds_ += std::chrono::duration<double>(Clock::now() - start).count();
  }

  void CheckAgree(const std::string& what, int64_t value) override {
    std::vector<at::Tensor> low = {torch::full({1}, value, torch::kInt64)};
    std::vector<at::Tensor> high = {low[0].clone()};
    Guarded("checking " + what, [&] {
      c10d::AllreduceOptions min_op, max_op;
      min_op.reduceOp = c10d::ReduceOp::MIN;
      max_op.reduceOp = c10d::ReduceOp::MAX;
      group_->allreduce(low, min_op)->wait();
      group_->allreduce(high, max_op)->wait();
    });
    const int64_t lo = low[0].item<int64_t>(), hi = high[0].item<int64_t>();
    RSD_CHECK(lo == hi,
              "rank {} of {}: the ranks disagree on {} (this rank: {}; values from {} to {}). Every rank must "
              "start with the same command, data, config and run directory (a shared file system across machines)",
              options_.rank, options_.world_size, what, value, lo, hi);
  }

  void Barrier() override {
    Guarded("a barrier", [&] { group_->barrier()->wait(); });
  }

 private:
  DistributedOptions options_;
  c10::intrusive_ptr<c10d::Store> store_;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group_;
  double comm_seconds_ = 0;

  // Gloo's messages start with a source location and may carry a backtrace: keep the first line.
  static std::string Short(const std::string& message) {
    const std::string line = message.substr(0, message.find('\n'));
    return line.size() > 300 ? line.substr(0, 300) + "…" : line;
  }

  // Which interface Gloo talks on: GLOO_SOCKET_IFNAME when set (as PyTorch reads it), loopback for a
  // job on one machine, else the address this host's name resolves to.
  static std::shared_ptr<::gloo::transport::Device> Device(const DistributedOptions& o) {
    if (const char* interface = std::getenv("GLOO_SOCKET_IFNAME"); interface != nullptr && *interface != '\0') {
      return c10d::ProcessGroupGloo::createDeviceForInterface(interface);
    }
    if (o.master_addr == "127.0.0.1" || o.master_addr == "localhost") {
      return c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1");
    }
    return c10d::ProcessGroupGloo::createDefaultDevice();
  }

  template <typename F>
  void Guarded(const std::string& what, F&& body) {
    try {
      body();
    } catch (const std::exception& e) {
      RSD_FAIL("rank {} of {}: {} failed: {}. Another rank has died, stalled for more than --dist-timeout ({} s) or "
               "lost its connection; training stops here, and the last checkpoint (written by rank 0) is intact: "
               "fix the cause and rerun with --resume",
               options_.rank, options_.world_size, what, Short(e.what()), options_.timeout_s);
    }
  }
};

}  // namespace

std::unique_ptr<ProcessGroup> ProcessGroup::Join(const DistributedOptions& options) {
  CheckDistributedOptions(options);
  // A rank that writes to the socket of a peer that has died would otherwise be killed by SIGPIPE
  // before Gloo can report EPIPE — the error naming the failure and --resume would never be
  // printed (seen in CI: rank 0 ended with signal 13 after rank 1 was killed). Python, and so
  // PyTorch's own launcher, ignores SIGPIPE at start-up; rsd does it when it joins a job.
  std::signal(SIGPIPE, SIG_IGN);
  return std::make_unique<GlooProcessGroup>(options);
}

#else  // no Gloo headers at build time

bool DistributedAvailable() { return false; }

std::unique_ptr<ProcessGroup> ProcessGroup::Join(const DistributedOptions& options) {
  CheckDistributedOptions(options);
  RSD_FAIL("this rsd was built without PyTorch's Gloo backend, so it cannot train across processes; install "
           "libgloo-dev (scripts/setup-deps.sh does) and rebuild, or train in one process");
}

#endif

}  // namespace rsd::distributed
