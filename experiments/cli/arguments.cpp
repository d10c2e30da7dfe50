// Shared argument handling of the nsr commands (see arguments.h).

#include "experiments/cli/arguments.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "sim/fetch_robot.h"

namespace nsr::cli {
namespace {

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

// `text` without leading and trailing blanks.
std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t");
  return text.substr(first, last - first + 1);
}

// "--flag: message" as a UsageError.
UsageError flag_error(std::string_view flag, const std::string& message) {
  return UsageError(std::string(flag) + ": " + message);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Option values
// ---------------------------------------------------------------------------------------------

double parse_number(std::string_view flag, std::string_view text) {
  const std::string_view token = trim(text);
  double value = 0.0;
  const char* const end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (token.empty() || ec == std::errc::invalid_argument || ptr != end) {
    throw flag_error(flag, "'" + std::string(token) + "' is not a number");
  }
  if (ec == std::errc::result_out_of_range || !std::isfinite(value)) {
    throw flag_error(flag, "'" + std::string(token) + "' is not a finite number");
  }
  return value;
}

std::vector<double> parse_number_list(std::string_view flag, std::string_view text,
                                      std::size_t count) {
  std::vector<std::string_view> tokens;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    tokens.push_back(text.substr(start, comma == std::string_view::npos ? comma : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (tokens.size() != count) {
    throw flag_error(flag, "expected " + std::to_string(count) + " comma-separated numbers, got " +
                               std::to_string(tokens.size()));
  }
  std::vector<double> values;
  values.reserve(count);
  for (const std::string_view token : tokens) values.push_back(parse_number(flag, token));
  return values;
}

int parse_integer(std::string_view flag, std::string_view text, int min_value, int max_value) {
  const std::string_view token = trim(text);
  int value = 0;
  const char* const end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (token.empty() || ec == std::errc::invalid_argument || ptr != end) {
    throw flag_error(flag, "'" + std::string(token) + "' is not an integer");
  }
  if (ec == std::errc::result_out_of_range || value < min_value || value > max_value) {
    throw flag_error(flag, "expected an integer in [" + std::to_string(min_value) + ", " +
                               std::to_string(max_value) + "], got " + std::string(token));
  }
  return value;
}

// ---------------------------------------------------------------------------------------------
// Files
// ---------------------------------------------------------------------------------------------

std::pair<int, int> parse_image_size(std::string_view flag, std::string_view text, int min_size,
                                     int max_size, bool even) {
  const std::size_t x = text.find_first_of("xX");
  if (x == std::string_view::npos)
    throw UsageError(std::string(flag) + ": expected WxH (e.g. 640x480), got '" +
                     std::string(text) + "'");
  const int width = parse_integer(flag, text.substr(0, x), min_size, max_size);
  const int height = parse_integer(flag, text.substr(x + 1), min_size, max_size);
  if (even && (width % 2 != 0 || height % 2 != 0))
    throw UsageError(std::string(flag) + ": width and height must be even, got '" +
                     std::string(text) + "'");
  return {width, height};
}

std::string resolve_urdf_path(const std::string& flag_value) {
  const std::string path =
      flag_value.empty() ? sim::FetchRobotOptions::default_fetch_urdf_path() : flag_value;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw std::runtime_error("URDF file not found: '" + path + "'");
  }
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw std::runtime_error("URDF path is not a file: '" + path + "'");
  }
  if (!std::ifstream(path).good()) {
    throw std::runtime_error("URDF file not readable: '" + path + "'");
  }
  return path;
}

}  // namespace nsr::cli
