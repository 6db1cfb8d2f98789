// Logging and the progress line for long loops.
//
// Logging is spdlog's default logger writing to stderr; InitLogging sets its level once in main.
// ProgressLine redraws one status line (rate, ETA, latest metrics) on a terminal and stays silent
// when stderr is not a terminal (CI logs, pipes), so logs are not flooded with carriage returns.
//
//   rsd::core::ProgressLine progress("train", total_steps);
//   for (int64_t step = 1; step <= total_steps; ++step) progress.Update(step, "loss 0.031");
//   progress.Finish();
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace rsd::core {

// verbosity: 0 warnings only, 1 info (default), 2 debug.
void InitLogging(int verbosity);

class ProgressLine {
 public:
  ProgressLine(std::string label, int64_t total);
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  // Records that `done` of `total` items are complete; redraws at most ~10 times a second.
  void Update(int64_t done, const std::string& metrics = "");
  // Ends the line (prints the final state once on a terminal).
  void Finish();
  double ElapsedSeconds() const;

 private:
  void Draw(int64_t done, const std::string& metrics);
  std::string label_;
  int64_t total_;
  bool enabled_;
  bool finished_ = false;
  int64_t last_done_ = 0;
  std::string last_metrics_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace rsd::core
