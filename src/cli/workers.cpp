#include "workers.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fmt/format.h>
#include <poll.h>
#include <stdexcept>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace qbal::cli {

namespace {

// A worker's reply: whether it solved the row (else `size` bytes of failure message follow), and
// the size of what follows.
struct ReplyHeader {
  std::uint8_t solved = 0;
  std::uint64_t size = 0;
  std::int64_t solve_ns = 0;  // how long the row took the worker (for the coordinator's nap)
};

// MSG_NOSIGNAL: a peer that died gives EPIPE here, not a SIGPIPE that would end this process
// before it could say which worker died.
bool send_all(int fd, const void* data, std::size_t size) {
  const char* at = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::send(fd, at, size, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    at += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

// False at the end of the stream or on an error: the peer is gone.
bool receive_all(int fd, void* data, std::size_t size) {
  char* at = static_cast<char*>(data);
  while (size > 0) {
    const ssize_t n = ::recv(fd, at, size, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    at += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

// The worker's life: rows by index until the coordinator closes its end. _exit, never exit: the
// coordinator's destructors and atexit handlers (staged outputs among them) are not the worker's.
[[noreturn]] void serve(int fd, const SolveRow& solve) {
  for (;;) {
    std::uint64_t index = 0;
    if (!receive_all(fd, &index, sizeof index)) ::_exit(0);
    ReplyHeader header{1, 0};
    std::string bytes;
    const auto started = std::chrono::steady_clock::now();
    try {
      bytes = solve(static_cast<std::size_t>(index));
    } catch (const std::exception& e) {
      header.solved = 0;
      bytes = e.what();
    } catch (...) {
      header.solved = 0;
      bytes = "an exception that is not a std::exception";
    }
    header.size = bytes.size();
    header.solve_ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - started).count();
    if (!send_all(fd, &header, sizeof header) || !send_all(fd, bytes.data(), bytes.size())) ::_exit(0);
  }
}

// The coordinator's interrupt handler removes its temporary files; a worker must not run it (a
// worker killed alone would take the coordinator's files with it). Ignored signals stay ignored.
void default_interrupts() {
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction now {};
    if (::sigaction(sig, nullptr, &now) == 0 && now.sa_handler != SIG_IGN) std::signal(sig, SIG_DFL);
  }
}

std::string cause_of_death(int status) {
  if (WIFSIGNALED(status))
    return fmt::format("was killed by signal {} ({})", WTERMSIG(status), ::strsignal(WTERMSIG(status)));
  if (WIFEXITED(status)) return fmt::format("exited with status {}", WEXITSTATUS(status));
  return "ended";
}

void reap(pid_t pid, int* status) {
  while (::waitpid(pid, status, 0) < 0 && errno == EINTR) {
  }
}

}  // namespace

WorkerPool::WorkerPool(unsigned workers, SolveRow solve, DescribeRow describe) : describe_(std::move(describe)) {
  std::fflush(nullptr);  // or a worker would repeat what this process has buffered
  const pid_t coordinator = ::getpid();
  for (unsigned k = 0; k < workers; ++k) {
    int ends[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, ends) != 0)
      throw std::runtime_error(fmt::format("cannot start worker {}: socketpair: {}", k + 1, std::strerror(errno)));
    const pid_t pid = ::fork();
    if (pid < 0) {
      const int error = errno;
      ::close(ends[0]);
      ::close(ends[1]);
      throw std::runtime_error(fmt::format("cannot start worker {}: fork: {}", k + 1, std::strerror(error)));
    }
    if (pid == 0) {
      // A worker outlives no coordinator, even one killed by SIGKILL.
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != coordinator) ::_exit(1);
      default_interrupts();
      ::close(ends[0]);
      for (const Worker& earlier : workers_) ::close(earlier.socket);
      serve(ends[1], solve);
    }
    ::close(ends[1]);
    workers_.push_back({pid, ends[0], {}});
  }
}

WorkerPool::~WorkerPool() {
  for (const Worker& w : workers_) {
    if (w.pid > 0 && !w.queued.empty()) ::kill(w.pid, SIGKILL);
    ::close(w.socket);
  }
  for (const Worker& w : workers_)
    if (w.pid > 0) reap(w.pid, nullptr);
}

void WorkerPool::hand_out(std::size_t number, std::size_t index) {
  Worker& w = workers_[number];
  w.queued.push_back(index);
  const std::uint64_t message = index;
  if (!send_all(w.socket, &message, sizeof message)) died(number);
}

void WorkerPool::died(std::size_t number) {
  Worker& w = workers_[number];
  int status = 0;
  reap(w.pid, &status);
  const pid_t pid = w.pid;
  w.pid = -1;
  throw std::runtime_error(fmt::format("worker {} (pid {}) {} while solving {}; no output was written", number + 1,
                                       pid, cause_of_death(status), describe_(w.queued.front())));
}

std::size_t rows_in_flight(RowCost cost) { return cost == RowCost::milliseconds ? 4 : 1; }

CoordinatorNap::CoordinatorNap(RowCost cost) : spare_rows_(rows_in_flight(cost) - 1) {}

void CoordinatorNap::row_done(std::chrono::nanoseconds solve_time) {
  recent_[done_++ % recent_.size()] = std::max(solve_time, std::chrono::nanoseconds::zero());
}

std::chrono::steady_clock::duration CoordinatorNap::length() const {
  const std::size_t kept = std::min(done_, recent_.size());
  if (spare_rows_ == 0 || kept == 0) return {};
  auto sorted = recent_;
  const auto end = sorted.begin() + static_cast<std::ptrdiff_t>(kept);
  const auto quick = sorted.begin() + static_cast<std::ptrdiff_t>(kept / 4);
  std::nth_element(sorted.begin(), quick, end);
  return std::min<std::chrono::steady_clock::duration>(*quick * spare_rows_ / 2, std::chrono::milliseconds(20));
}

void WorkerPool::run(std::size_t first, std::size_t count, const DeliverRow& deliver, RowCost cost) {
  const std::size_t end = first + count;
  std::size_t next = first;
  // Round by round, so that with few rows each worker gets one before any gets a second.
  for (std::size_t round = 0; round < rows_in_flight(cost); ++round)
    for (std::size_t k = 0; k < workers_.size() && next < end; ++k) hand_out(k, next++);
  std::vector<pollfd> polled;
  std::vector<std::size_t> numbers;
  CoordinatorNap nap(cost);
  int timeout_ms = -1;
  for (;;) {
    polled.clear();
    numbers.clear();
    for (std::size_t k = 0; k < workers_.size(); ++k)
      if (!workers_[k].queued.empty()) {
        polled.push_back({workers_[k].socket, POLLIN, 0});
        numbers.push_back(k);
      }
    if (polled.empty()) return;
    const int ready = ::poll(polled.data(), polled.size(), timeout_ms);
    if (ready < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(fmt::format("waiting for the workers failed: {}", std::strerror(errno)));
    }
    timeout_ms = ready == 0 ? -1 : 0;  // a look for more results before the next nap
    if (ready == 0) std::this_thread::sleep_for(nap.length());
    for (std::size_t p = 0; p < polled.size(); ++p) {
      if (polled[p].revents == 0) continue;
      const std::size_t k = numbers[p];
      Worker& w = workers_[k];
      ReplyHeader header;
      std::string bytes;
      if (!receive_all(w.socket, &header, sizeof header)) died(k);
      bytes.resize(header.size);
      if (!receive_all(w.socket, bytes.data(), bytes.size())) died(k);
      // A worker answers its rows in the order it was given them.
      const std::size_t index = w.queued.front();
      if (header.solved == 0)
        throw std::runtime_error(fmt::format("{} (worker {}, pid {}, solving {})", bytes, k + 1, w.pid, describe_(index)));
      w.queued.pop_front();
      // The next row goes out before this one is delivered: the worker need not wait for that.
      if (next < end) hand_out(k, next++);
      deliver(index, std::move(bytes));
      nap.row_done(std::chrono::nanoseconds(header.solve_ns));
    }
  }
}

}  // namespace qbal::cli
