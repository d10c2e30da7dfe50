// Fuzz harness of the action files of `nsr rollout --actions` (experiments/cli/action_file):
// feeds the input as a file's text to parse_actions and checks that what it accepts is at least
// one action of four finite numbers.

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "experiments/cli/action_file.h"
#include "fuzz/fuzz_support.h"

// ---------------------------------------------------------------------------------------------
// The harness
// ---------------------------------------------------------------------------------------------

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<Eigen::Vector4d> actions;
  try {
    actions = nsr::cli::parse_actions(nsr::fuzz::as_text(data, size), "fuzz.actions");
  } catch (const std::runtime_error& error) {
    nsr::fuzz::expect_one_line_error(error);
    return 0;
  }
  if (actions.empty()) nsr::fuzz::finding("parse_actions accepted a file without actions");
  for (const Eigen::Vector4d& action : actions)
    if (!action.allFinite()) nsr::fuzz::finding("parse_actions accepted a non-finite action");
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Seeds: the test suite's action files
// ---------------------------------------------------------------------------------------------

std::vector<nsr::fuzz::GeneratedSeed> nsr::fuzz::generated_seeds() {
  std::vector<GeneratedSeed> seeds;
  for (const char* name : {"push_60", "bad_count", "bad_number", "no_actions"})
    seeds.push_back({name, project_file(std::string("tests/data/actions/") + name + ".actions")});
  seeds.push_back({"commas_and_comments",
                   "# x y z gripper\n0.5, -0.25, +1e-3, 1 # open\n\n"
                   "\t-1\t0\t0.0\t-1\r\n"});
  return seeds;
}
