#include "rsd/core/thread_pool.h"

#include <algorithm>

#include "rsd/core/error.h"

namespace rsd::core {

ThreadPool::ThreadPool(int threads) {
  RSD_CHECK(threads >= 1, "a thread pool needs at least 1 thread, got {}", threads);
  for (int w = 0; w < threads - 1; ++w) workers_.emplace_back([this, w] { WorkerLoop(w); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void ThreadPool::RunBlock(int block, int blocks) {
  // Block b covers [b·n/blocks, (b+1)·n/blocks): contiguous and fixed for a given (n, blocks).
  const int begin = static_cast<int>(static_cast<int64_t>(n_) * block / blocks);
  const int end = static_cast<int>(static_cast<int64_t>(n_) * (block + 1) / blocks);
  try {
    for (int i = begin; i < end; ++i) (*body_)(i);
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!error_) error_ = std::current_exception();
  }
}

void ThreadPool::WorkerLoop(int worker) {
  int seen = 0;
  while (true) {
    int blocks = 0;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      blocks = blocks_;
    }
    // Worker w runs block w + 1 (the caller runs block 0) when the loop has that many blocks.
    if (worker + 1 < blocks) RunBlock(worker + 1, blocks);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (--pending_ == 0) finished_.notify_one();
    }
  }
}

void ThreadPool::ParallelFor(int n, const std::function<void(int)>& body) {
  if (n <= 0) return;
  const int blocks = std::min(n, threads());
  if (blocks == 1) {
    for (int i = 0; i < n; ++i) body(i);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    body_ = &body;
    n_ = n;
    blocks_ = blocks;
    pending_ = static_cast<int>(workers_.size());
    error_ = nullptr;
    ++generation_;
  }
  start_.notify_all();
  RunBlock(0, blocks);
  std::exception_ptr error;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    finished_.wait(lock, [&] { return pending_ == 0; });
    body_ = nullptr;
    error = error_;
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace rsd::core
