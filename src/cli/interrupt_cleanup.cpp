#include "interrupt_cleanup.hpp"

#include <array>
#include <atomic>
#include <climits>
#include <csignal>
#include <cstring>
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

extern "C" void remove_registered_and_reraise(int signal_number) {
  // Files first, so that the directories holding them are empty when rmdir comes.
  for (Slot& s : slots)
    if (s.state.load() == ready) ::unlink(s.path);
  for (Slot& s : slots)
    if (s.state.load() == ready) ::rmdir(s.path);
  std::signal(signal_number, SIG_DFL);
  std::raise(signal_number);
}

}  // namespace

void install_interrupt_cleanup() {
  static_assert(std::atomic<int>::is_always_lock_free, "the handler needs lock-free slot states");
  for (const int signal_number : {SIGINT, SIGTERM, SIGHUP}) std::signal(signal_number, remove_registered_and_reraise);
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

}  // namespace qbal::cli
