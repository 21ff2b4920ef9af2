#include "restart/termination.hpp"

#include <csignal>
#include <initializer_list>

namespace arena {
namespace {

volatile std::sig_atomic_t received = 0;  // the first signal's number, 0 before any

extern "C" void on_terminate(int signal_number) {
  if (received == 0) {
    received = signal_number;
  } else {
    // Async-signal-safe (POSIX): restore the default action; the next signal of this kind ends
    // the process even if the current step is long.
    struct sigaction action {};
    action.sa_handler = SIG_DFL;
    sigemptyset(&action.sa_mask);
    sigaction(signal_number, &action, nullptr);
  }
}

}  // namespace

void install_termination_handler() {
  for (const int signal_number : {SIGTERM, SIGINT, SIGHUP}) {
    struct sigaction previous {};
    if (sigaction(signal_number, nullptr, &previous) == 0 && previous.sa_handler == SIG_IGN) continue;
    struct sigaction action {};
    action.sa_handler = on_terminate;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART;  // a signal during a write does not fail the write
    sigaction(signal_number, &action, nullptr);
  }
}

bool termination_requested() { return received != 0; }

const char* termination_signal_name() {
  switch (received) {
    case SIGTERM:
      return "SIGTERM";
    case SIGINT:
      return "SIGINT";
    case SIGHUP:
      return "SIGHUP";
    default:
      return "";
  }
}

}  // namespace arena
