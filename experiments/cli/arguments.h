#pragma once
// Shared argument handling of the nsr commands: the usage-error type, strict number parsing
// of option values, and resolution of the --urdf option.

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sim/printable_text.h"

namespace nsr::cli {

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

// A malformed command line (bad option value); reported as one line with exit code 2.
class UsageError : public std::runtime_error {
 public:
  // `what` with its control characters escaped (option values may hold them), so one line.
  explicit UsageError(const std::string& what) : std::runtime_error(sim::printable_text(what)) {}
};

// Exit code of a usage error (unknown command, unknown or malformed option).
inline constexpr int kUsageExitCode = 2;
// Exit code of a failure while running a command (an exception from the library).
inline constexpr int kFailureExitCode = 1;

// ---------------------------------------------------------------------------------------------
// Option values
// ---------------------------------------------------------------------------------------------

// Parses one finite number (surrounding blanks allowed); throws UsageError naming `flag`.
double parse_number(std::string_view flag, std::string_view text);

// Parses exactly `count` comma-separated finite numbers; throws UsageError naming `flag`, e.g.
// "--joints: expected 7 comma-separated numbers, got 3".
std::vector<double> parse_number_list(std::string_view flag, std::string_view text,
                                      std::size_t count);

// Parses an integer in [min_value, max_value]; throws UsageError naming `flag`.
int parse_integer(std::string_view flag, std::string_view text, int min_value, int max_value);

// Width and height of "WxH" (e.g. 640x480), each in [min_size, max_size] and, with
// `even`, even (H.264 yuv420p needs even sizes); throws UsageError naming `flag`.
std::pair<int, int> parse_image_size(std::string_view flag, std::string_view text, int min_size,
                                     int max_size, bool even = false);

// The URDF a command loads: `flag_value`, or the project's robots/fetch.urdf when empty.
// Throws std::runtime_error naming the file when it is not a readable regular file.
std::string resolve_urdf_path(const std::string& flag_value);

}  // namespace nsr::cli
