#pragma once
// The nsr command line: builds the CLI11 app with every command, parses, dispatches, and turns
// every error into one line on the error stream with the project's exit codes.

#include <iosfwd>

namespace nsr::cli {

// ---------------------------------------------------------------------------------------------
// Entry point
// ---------------------------------------------------------------------------------------------

// Runs `nsr` with the given command line, writing results and help to `out` and errors to
// `err`. Returns the exit code:
//   0  success, or --help
//   1  the command failed (an exception from the library), one line "nsr <cmd>: error: ..."
//   2  usage error (no command, unknown command, unknown or malformed option), one line
//      "nsr[ <cmd>]: error: ..." (no command: the help text instead)
int run_nsr(int argc, char** argv, std::ostream& out, std::ostream& err);

}  // namespace nsr::cli
