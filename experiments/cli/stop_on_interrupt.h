#pragma once
// Ctrl-C for the long commands (`nsr train`, and `nsr sweep` with `nsr campaign` through it):
// while a StopOnInterrupt lives, SIGINT and SIGTERM only raise a flag, which the command polls
// to stop at its next safe point (a run finishes its cycle and checkpoints; a sweep passes
// SIGINT on to its runs and waits for them). The handlers that were there come back when it
// goes.

#include <signal.h>

#include <atomic>

namespace nsr::cli {

class StopOnInterrupt {
 public:
  // Clears the flag and installs the handlers of SIGINT and SIGTERM that raise it.
  StopOnInterrupt();
  // Restores the handlers that were there before.
  ~StopOnInterrupt();
  StopOnInterrupt(const StopOnInterrupt&) = delete;
  StopOnInterrupt& operator=(const StopOnInterrupt&) = delete;

  // The flag the signals raise (one per process, as the handlers are).
  static std::atomic<bool>& requested();

 private:
  struct sigaction previous_interrupt_ {};  // SIGINT's handler before this one
  struct sigaction previous_terminate_ {};  // SIGTERM's
};

}  // namespace nsr::cli
