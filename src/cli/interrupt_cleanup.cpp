#include "interrupt_cleanup.hpp"

#include <array>
#include <atomic>
#include <climits>
#include <csignal>
#include <cstring>
#include <pthread.h>
#include <sys/wait.h>
#include <unistd.h>

#include "qbal/errors.hpp"

namespace qbal::cli {
namespace {

// A slot is free, being written (the handler skips it: its path may be half there), or ready.
enum SlotState : int { free_slot = 0, writing = 1, ready = 2 };

struct Slot {
  std::atomic<int> state{free_slot};
  char path[PATH_MAX];
};

constexpr std::size_t slot_count = 256;
std::array<Slot, slot_count> slots;
std::atomic<pid_t> child{0};

// Who owns the process's files: nobody special (idle), a CommitSection (committing, with the
// number of a signal held back in the bits above `signal_shift`), or a handler removing them
// (dying). One word, so that a handler on another thread and the committing thread agree.
enum CommitState : int { idle = 0, committing = 1, dying = 2 };
constexpr int signal_shift = 8;
std::atomic<int> commit_state{idle};

constexpr std::array<int, 3> interrupts{SIGINT, SIGTERM, SIGHUP};

sigset_t interrupt_set() {
  sigset_t set;
  sigemptyset(&set);
  for (const int signal_number : interrupts) sigaddset(&set, signal_number);
  return set;
}

// Whether this handler is the one to clean up: false when a commit is under way (the signal is
// then held back for CommitSection's end) or another handler already cleans up.
bool take_over(int signal_number) {
  int state = commit_state.load();
  while (state != dying) {
    const int next = state == idle ? dying : committing | (signal_number << signal_shift);
    if (commit_state.compare_exchange_weak(state, next)) return next == dying;
  }
  return false;
}

extern "C" void remove_registered_and_reraise(int signal_number) {
  if (!take_over(signal_number)) return;
  // The child first, so that it writes nothing more into what is removed next. SIGKILL, not the
  // signal that came: gnuplot's own SIGINT handler calls malloc (through cairo), so a SIGINT landing
  // while gnuplot is inside malloc deadlocks it, and this waitpid with it (seen in the kill tests:
  // qbal and gnuplot both stuck for good). What gnuplot was drawing is a temporary removed below.
  if (const pid_t pid = child.load(); pid > 0) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
  }
  // Files, then the directories holding them, empty by then.
  for (Slot& s : slots)
    if (s.state.load() == ready) ::unlink(s.path);
  for (Slot& s : slots)
    if (s.state.load() == ready) ::rmdir(s.path);
  struct sigaction default_action {};
  default_action.sa_handler = SIG_DFL;
  ::sigaction(signal_number, &default_action, nullptr);
  ::raise(signal_number);  // pending until this handler returns, then it ends the process
}

// Caught rather than ignored: the write that crossed the limit then fails with EFBIG, which qbal
// reports (exit 3) after removing its temporaries; and, unlike an ignored signal, a caught one is
// reset by exec, so gnuplot dies of it rather than leaving a truncated picture that looks whole.
extern "C" void fail_the_write(int) {}

}  // namespace

void install_interrupt_cleanup() {
  static_assert(std::atomic<int>::is_always_lock_free && std::atomic<pid_t>::is_always_lock_free,
                "the handler needs lock-free state");
  for (std::size_t k = 0; k < interrupts.size(); ++k) {
    struct sigaction current {};
    ::sigaction(interrupts[k], nullptr, &current);
    // An ignored signal stays ignored: under nohup, or started in the background by a script, qbal
    // must go on as before rather than die of a SIGHUP or SIGINT it was meant not to see.
    if (current.sa_handler == SIG_IGN) continue;
    struct sigaction cleanup {};
    cleanup.sa_handler = remove_registered_and_reraise;
    sigemptyset(&cleanup.sa_mask);
    ::sigaction(interrupts[k], &cleanup, nullptr);
  }
  struct sigaction file_too_large {};
  file_too_large.sa_handler = fail_the_write;
  file_too_large.sa_flags = SA_RESTART;
  sigemptyset(&file_too_large.sa_mask);
  ::sigaction(SIGXFSZ, &file_too_large, nullptr);
}

RemoveOnInterrupt::RemoveOnInterrupt(const std::filesystem::path& path) {
  const std::string& text = path.native();
  if (text.size() >= PATH_MAX) return;
  for (std::size_t k = 0; k < slot_count; ++k) {
    int expected = free_slot;
    if (!slots[k].state.compare_exchange_strong(expected, writing)) continue;
    std::memcpy(slots[k].path, text.c_str(), text.size() + 1);
    slots[k].state.store(ready);
    slot_ = static_cast<std::ptrdiff_t>(k);
    return;
  }
}

RemoveOnInterrupt::~RemoveOnInterrupt() {
  if (slot_ >= 0) slots[static_cast<std::size_t>(slot_)].state.store(free_slot);
}

InterruptsBlocked::InterruptsBlocked() {
  const sigset_t set = interrupt_set();
  ::pthread_sigmask(SIG_BLOCK, &set, &before_);
}

InterruptsBlocked::~InterruptsBlocked() { ::pthread_sigmask(SIG_SETMASK, &before_, nullptr); }

KillChildOnInterrupt::KillChildOnInterrupt(pid_t pid) { child.store(pid); }
KillChildOnInterrupt::~KillChildOnInterrupt() { child.store(0); }

CommitSection::CommitSection() {
  // Claimed before the mask is set: a signal in between finds the commit under way and is held.
  int expected = idle;
  if (!commit_state.compare_exchange_strong(expected, committing)) {
    // A handler on another thread is removing the temporaries and ends the process: committing
    // what is left of them would leave a partial set.
    if (expected == dying)
      for (;;) ::pause();
    throw InternalError("CommitSection nested in another");
  }
  const sigset_t set = interrupt_set();
  sigset_t before;
  ::pthread_sigmask(SIG_BLOCK, &set, &before);
  for (std::size_t k = 0; k < interrupts.size(); ++k)
    if (sigismember(&before, interrupts[k]) == 0) newly_blocked_ |= 1u << k;
}

CommitSection::~CommitSection() {
  const int held_back = commit_state.exchange(idle) >> signal_shift;
  // A signal sent to this thread meanwhile is delivered here, one held back by another thread's
  // handler next; either way the handler now finds the commit done and its temporaries released.
  sigset_t set;
  sigemptyset(&set);
  for (std::size_t k = 0; k < interrupts.size(); ++k)
    if ((newly_blocked_ & (1u << k)) != 0) sigaddset(&set, interrupts[k]);
  ::pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  if (held_back != 0) ::raise(held_back);
}

}  // namespace qbal::cli
