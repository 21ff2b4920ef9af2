#include "restart/termination.hpp"

#include <csignal>

namespace arena {
namespace {
volatile std::sig_atomic_t requested = 0;
extern "C" void on_terminate(int) { requested = 1; }
}  // namespace

void install_termination_handler() { std::signal(SIGTERM, on_terminate); }
bool termination_requested() { return requested != 0; }

}  // namespace arena
