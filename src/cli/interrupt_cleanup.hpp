#pragma once
// What qbal leaves behind when it is interrupted (SIGINT, SIGTERM, SIGHUP): nothing of its own.
// Destructors do not run on a signal, so files in the making (an atomic write's temporary file,
// gnuplot's script and log, staged pictures and their scratch directory) are registered here for
// as long as they exist, and the signal handler removes them with async-signal-safe calls only
// (unlink, then rmdir) before the signal takes its default course. Outputs already committed are
// whole files and stay; an interrupted atomic write leaves the previous file untouched. The
// renames that commit a set of outputs run in a CommitSection, so that an interrupt comes before
// the set is committed or after, never in between.
//
// Best effort by design: paths longer than PATH_MAX, or more than a few hundred at once, are not
// registered (a warning is not worth a failed run).
#include <csignal>
#include <cstddef>
#include <filesystem>
#include <sys/types.h>

namespace qbal::cli {

// Installs the handler for the interrupts that are not ignored (an ignored one, as under nohup,
// stays ignored), and turns SIGXFSZ (a write beyond the file-size limit) into a failed write that
// qbal reports, instead of a death that would leave temporaries behind. main calls it once.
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

// While it lives, SIGINT, SIGTERM and SIGHUP are blocked in the thread that made it; one sent
// meanwhile waits and then takes its course. For what an interrupt must not cut in two: starting a
// child and registering it with KillChildOnInterrupt (an interrupt in between would end qbal and
// leave the child running). A child spawned meanwhile gets mask_before() (POSIX_SPAWN_SETSIGMASK).
// Holds nothing back in other threads: the signal would run its handler there. So a thread that runs
// while this one spawns must have been started with the interrupts blocked (made under one of
// these, it inherits the mask; the map's CSV formatter is).
class InterruptsBlocked {
 public:
  InterruptsBlocked();
  ~InterruptsBlocked();
  InterruptsBlocked(const InterruptsBlocked&) = delete;
  InterruptsBlocked& operator=(const InterruptsBlocked&) = delete;
  const sigset_t& mask_before() const { return before_; }

 private:
  sigset_t before_;
};

// While it lives, the handler first ends child process `pid` (gnuplot) with SIGKILL and waits for
// it, so that the child writes nothing into what the handler then removes. SIGKILL because gnuplot's
// own SIGINT handler can deadlock (it allocates memory), and the wait would then never end.
class KillChildOnInterrupt {
 public:
  explicit KillChildOnInterrupt(pid_t pid);
  ~KillChildOnInterrupt();
  KillChildOnInterrupt(const KillChildOnInterrupt&) = delete;
  KillChildOnInterrupt& operator=(const KillChildOnInterrupt&) = delete;
};

// While it lives, SIGINT, SIGTERM and SIGHUP wait: blocked in the thread that made it, held back by
// the handler in any other. When it ends, a signal that came meanwhile takes its course. The
// caller releases the RemoveOnInterrupt of what it committed before the section ends. Not nested.
class CommitSection {
 public:
  CommitSection();
  ~CommitSection();
  CommitSection(const CommitSection&) = delete;
  CommitSection& operator=(const CommitSection&) = delete;

 private:
  unsigned newly_blocked_ = 0;  // bit k: interrupt k was not blocked before
};

}  // namespace qbal::cli
