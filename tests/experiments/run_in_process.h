#pragma once
// Runs the nsr command line in-process for the command-line tests.

#include <sstream>
#include <string>
#include <vector>

#include "experiments/cli/app.h"

namespace nsr::cli::test_support {

// What one run of nsr produced.
struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Runs `nsr args...` through run_nsr, capturing its output streams.
inline RunResult run(const std::vector<std::string>& args) {
  std::vector<std::string> storage{"nsr"};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& arg : storage) argv.push_back(arg.data());
  argv.push_back(nullptr);
  std::ostringstream out;
  std::ostringstream err;
  RunResult result;
  result.exit_code = run_nsr(static_cast<int>(storage.size()), argv.data(), out, err);
  result.out = out.str();
  result.err = err.str();
  return result;
}

}  // namespace nsr::cli::test_support
