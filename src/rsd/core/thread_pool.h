// ThreadPool: a fixed set of worker threads that run one parallel loop at a time. VectorEnv uses it
// to step its MuJoCo copies side by side (each copy owns its mjData, so iterations are independent).
//
//   rsd::core::ThreadPool pool(2);                       // 2 = the caller plus one worker
//   pool.ParallelFor(100, [&](int i) { envs[i]->Step(actions[i]); });
//
// The calling thread takes part in the loop, so ThreadPool(1) starts no thread and runs inline.
// Iterations are handed out in contiguous blocks, one per thread, so the assignment (and any
// per-thread floating-point order) does not depend on timing. An exception thrown by an iteration
// is rethrown by ParallelFor once every thread has stopped.
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace rsd::core {

class ThreadPool {
 public:
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  void ParallelFor(int n, const std::function<void(int)>& body);

 private:
  void WorkerLoop(int worker);
  void RunBlock(int block, int blocks);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, finished_;
  const std::function<void(int)>* body_ = nullptr;
  int n_ = 0;
  int blocks_ = 0;
  int generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace rsd::core
