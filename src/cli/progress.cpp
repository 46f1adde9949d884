#include "progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

namespace qbal::cli {

std::function<void(std::string_view, double)> stage_lines(std::string head) {
  return [head = std::move(head)](std::string_view stage, double elapsed_s) {
    if (elapsed_s < progress_after_s) return;
    try {
      fmt::print(stderr, "{}{:.1f} s: {}\n", head, elapsed_s, stage);
    } catch (...) {
      // stderr closed or full: the run goes on without its progress line.
    }
  };
}

namespace {
constexpr auto quiet_period = std::chrono::seconds(1);
constexpr auto print_interval = std::chrono::milliseconds(200);
}  // namespace

Progress::Progress(std::string label, std::size_t total)
    : label_(std::move(label)), total_(total), start_(std::chrono::steady_clock::now()), last_print_(start_) {}

Progress::~Progress() {
  std::lock_guard lock(mutex_);
  if (printed_) print_locked(true);
}

void Progress::advance(std::size_t count) {
  done_.fetch_add(count, std::memory_order_relaxed);
  const auto now = std::chrono::steady_clock::now();
  if (now - start_ < quiet_period) return;
  std::unique_lock lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || now - last_print_ < print_interval) return;
  last_print_ = now;
  print_locked(false);
}

void Progress::stage(const std::string& message) {
  std::lock_guard lock(mutex_);
  stage_ = message;
  if (std::chrono::steady_clock::now() - start_ >= quiet_period) print_locked(false);
}

void Progress::print_locked(bool final_line) {
  printed_ = true;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::size_t done = done_.load(std::memory_order_relaxed);
  const double percent = total_ == 0 ? 100.0 : 100.0 * static_cast<double>(done) / static_cast<double>(total_);
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  fmt::print(stderr, "{}{}: {}/{} ({:.0f}%){}{} {:.1f} s{}", tty ? "\r" : "", label_, done, total_, percent,
             stage_.empty() ? "" : " ", stage_, elapsed, (final_line || !tty) ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace qbal::cli
