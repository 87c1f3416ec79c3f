// The interrupt flag: set by the handler, read by the run loop after each step.
#include "solver/commands/interrupt.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>

namespace ff {
namespace {

std::atomic<int> caught{0};  // lock-free: the signal may land on any thread
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_interrupt(int sig) {
  if (caught.exchange(sig)) _exit(128 + sig);  // the second: at once (async-signal-safe)
}

}  // namespace

void catch_interrupts() {
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // a write under way goes on; the loop looks at the flag
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGUSR1, &sa, nullptr);  // (mpirun passes it on to every rank and waits for them)
}

int interrupt_signal() { return caught.load(); }

const char* signal_name(int sig) {
  return sig == SIGINT    ? "SIGINT"
         : sig == SIGTERM ? "SIGTERM"
         : sig == SIGUSR1 ? "SIGUSR1"
                          : "a signal";
}

}  // namespace ff
