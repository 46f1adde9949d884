#pragma once
// Progress on stderr for long runs: silent for the first second (short runs print nothing), then a
// line at most every 0.2 s with done/total, percent and elapsed time; a final line when done.
// Thread-safe: advance() may be called from worker threads.
#include <atomic>
#include <chrono>
#include <cstddef>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>

namespace qbal::cli {

// An optimizer's stage lines on stderr (OptimizeOptions::on_stage) only once a run has lasted this
// long: short runs print nothing, as Progress does.
inline constexpr double progress_after_s = 1.0;

// An OptimizeOptions::on_stage that prints "HEAD{elapsed} s: STAGE" on stderr once a run has lasted
// progress_after_s. It never throws: a line that cannot be printed must not stop the solver.
std::function<void(std::string_view stage, double elapsed_s)> stage_lines(std::string head);

class Progress {
 public:
  Progress(std::string label, std::size_t total);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void advance(std::size_t count = 1);
  // A stage message (e.g. "local polish"), shown under the same one-second rule.
  void stage(const std::string& message);

 private:
  void print_locked(bool final_line);

  std::string label_;
  std::size_t total_;
  std::atomic<std::size_t> done_{0};
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
  std::string stage_;
  bool printed_ = false;
  std::mutex mutex_;
};

}  // namespace qbal::cli
