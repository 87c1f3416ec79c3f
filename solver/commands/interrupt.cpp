// The interrupt flag: set by the handler, read by the run loop after each step.
#include "solver/commands/interrupt.hpp"

#include <unistd.h>

#include <csignal>

namespace ff {
namespace {

volatile std::sig_atomic_t caught = 0;

extern "C" void on_interrupt(int sig) {
  if (caught) _exit(128 + sig);  // the second: at once (async-signal-safe)
  caught = sig;
}

}  // namespace

void catch_interrupts() {
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // a write under way goes on; the loop looks at the flag
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int interrupt_signal() { return caught; }

const char* signal_name(int sig) {
  return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal";
}

}  // namespace ff
