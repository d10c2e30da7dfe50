// nsr: the command-line program of nsr-bullet. All logic lives in the nsr_cli library
// (experiments/cli/), so the tests can run the commands in-process.

#include <exception>
#include <iostream>

#include "experiments/cli/app.h"

// Runs the nsr command line on the process's streams and returns its exit code (run_nsr
// already reports every std::exception as one line; this is the last resort).
int main(int argc, char** argv) {
  try {
    return nsr::cli::run_nsr(argc, argv, std::cout, std::cerr);
  } catch (const std::exception& e) {
    std::cerr << "nsr: error: " << e.what() << '\n';
    return 1;
  } catch (...) {
    std::cerr << "nsr: error: unknown exception\n";
    return 1;
  }
}
