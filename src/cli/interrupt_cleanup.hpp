#pragma once
// What qbal leaves behind when it is interrupted (SIGINT, SIGTERM, SIGHUP): nothing of its own.
// Destructors do not run on a signal, so files in the making (an atomic write's temporary file,
// gnuplot's script and log, staged pictures and their scratch directory) are registered here for
// as long as they exist, and the signal handler removes them with async-signal-safe calls only
// (unlink, then rmdir) before the signal takes its default course. Outputs already committed are
// whole files and stay; an interrupted atomic write leaves the previous file untouched.
//
// Best effort by design: paths longer than PATH_MAX, or more than a few hundred at once, are not
// registered (a warning is not worth a failed run).
#include <cstddef>
#include <filesystem>
#include <sys/types.h>

namespace qbal::cli {

// Installs the handler for the signals that are not ignored (an ignored one, as under nohup,
// stays ignored); main calls it once.
void install_interrupt_cleanup();

// Registers `path` (a file, or a directory whose files are registered too) for its lifetime.
class RemoveOnInterrupt {
 public:
  explicit RemoveOnInterrupt(const std::filesystem::path& path);
  ~RemoveOnInterrupt();
  RemoveOnInterrupt(const RemoveOnInterrupt&) = delete;
  RemoveOnInterrupt& operator=(const RemoveOnInterrupt&) = delete;

 private:
  std::ptrdiff_t slot_ = -1;  // -1: not registered
};

// While it lives, the handler first passes the signal on to child process `pid` (gnuplot) and
// waits for it, so that the child writes nothing into what the handler then removes.
class InterruptForwarding {
 public:
  explicit InterruptForwarding(pid_t pid);
  ~InterruptForwarding();
  InterruptForwarding(const InterruptForwarding&) = delete;
  InterruptForwarding& operator=(const InterruptForwarding&) = delete;
};

}  // namespace qbal::cli
