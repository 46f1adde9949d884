#include "interrupt_cleanup.hpp"

#include <array>
#include <atomic>
#include <climits>
#include <csignal>
#include <cstring>
#include <sys/wait.h>
#include <unistd.h>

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

extern "C" void remove_registered_and_reraise(int signal_number) {
  // The child first, so that it writes nothing more into what is removed next.
  if (const pid_t pid = child.load(); pid > 0) {
    ::kill(pid, signal_number);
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
  ::raise(signal_number);
}

}  // namespace

void install_interrupt_cleanup() {
  static_assert(std::atomic<int>::is_always_lock_free && std::atomic<pid_t>::is_always_lock_free,
                "the handler needs lock-free state");
  for (const int signal_number : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction current {};
    ::sigaction(signal_number, nullptr, &current);
    // An ignored signal stays ignored: under nohup, or started in the background by a script, qbal
    // must go on as before rather than die of a SIGHUP or SIGINT it was meant not to see.
    if (current.sa_handler == SIG_IGN) continue;
    struct sigaction cleanup {};
    cleanup.sa_handler = remove_registered_and_reraise;
    sigemptyset(&cleanup.sa_mask);
    ::sigaction(signal_number, &cleanup, nullptr);
  }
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

InterruptForwarding::InterruptForwarding(pid_t pid) { child.store(pid); }
InterruptForwarding::~InterruptForwarding() { child.store(0); }

}  // namespace qbal::cli
