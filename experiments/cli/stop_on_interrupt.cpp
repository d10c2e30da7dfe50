// Ctrl-C for the long commands (see stop_on_interrupt.h).

#include "experiments/cli/stop_on_interrupt.h"

namespace nsr::cli {

namespace {

// The flag; lock-free, so that the handler may set it.
std::atomic<bool> g_stop_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free);

// The handler of SIGINT and SIGTERM.
extern "C" void request_stop(int) { g_stop_requested.store(true); }

}  // namespace

StopOnInterrupt::StopOnInterrupt() {
  g_stop_requested.store(false);
  struct sigaction action {};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &previous_interrupt_);
  sigaction(SIGTERM, &action, &previous_terminate_);
}

StopOnInterrupt::~StopOnInterrupt() {
  sigaction(SIGINT, &previous_interrupt_, nullptr);
  sigaction(SIGTERM, &previous_terminate_, nullptr);
}

std::atomic<bool>& StopOnInterrupt::requested() { return g_stop_requested; }

}  // namespace nsr::cli
