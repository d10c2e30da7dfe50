// Action files of `nsr rollout --actions` (see action_file.h).

#include "experiments/cli/action_file.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "sim/printable_text.h"

namespace nsr::cli {
namespace {

// ---------------------------------------------------------------------------------------------
// Lines
// ---------------------------------------------------------------------------------------------

// Numbers per action.
constexpr std::size_t kActionSize = 4;

// `text` without leading and trailing blanks.
std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

// The fields of a line without its comment: split at commas when it has any (each field
// trimmed, empty fields kept so that they are reported), else at runs of blanks.
std::vector<std::string_view> fields_of(std::string_view line) {
  std::vector<std::string_view> fields;
  if (line.find(',') != std::string_view::npos) {
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      fields.push_back(
          trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
      if (comma == std::string_view::npos) return fields;
      start = comma + 1;
    }
  }
  std::size_t pos = 0;
  while ((pos = line.find_first_not_of(" \t\r", pos)) != std::string_view::npos) {
    const std::size_t end = line.find_first_of(" \t\r", pos);
    fields.push_back(line.substr(pos, end == std::string_view::npos ? end : end - pos));
    pos = end;
  }
  return fields;
}

// `field` in single quotes followed by `why` (built by appending: GCC 12 warns falsely about
// "'" + std::string).
std::string quoted(std::string_view field, std::string_view why) {
  std::string text(1, '\'');
  text.append(sim::printable_text(field)).append("' ").append(why);
  return text;
}

// The finite number `field` ("+1", "-0.5", "1e-3", ...), or an error text for the message.
bool parse_field(std::string_view field, double& value, std::string& problem) {
  std::string_view digits = field;
  if (digits.size() > 1 && digits.front() == '+' && digits[1] != '-') digits.remove_prefix(1);
  const char* const end = digits.data() + digits.size();
  const auto [ptr, ec] = std::from_chars(digits.data(), end, value);
  if (field.empty()) {
    problem = "an empty field";
  } else if (ec == std::errc::invalid_argument || ptr != end) {
    problem = quoted(field, "(not a number)");
  } else if (ec == std::errc::result_out_of_range || !std::isfinite(value)) {
    problem = quoted(field, "(not a finite number)");
  } else {
    return true;
  }
  return false;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Parsing
// ---------------------------------------------------------------------------------------------

std::vector<Eigen::Vector4d> parse_actions(std::string_view text, const std::string& name) {
  std::vector<Eigen::Vector4d> actions;
  std::size_t line_number = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t newline = text.find('\n', start);
    std::string_view line =
        text.substr(start, newline == std::string_view::npos ? newline : newline - start);
    start = newline == std::string_view::npos ? text.size() : newline + 1;
    ++line_number;

    line = trim(line.substr(0, line.find('#')));
    if (line.empty()) continue;
    const std::string where = name + ":" + std::to_string(line_number) + ": expected " +
                              std::to_string(kActionSize) + " numbers, got ";
    const std::vector<std::string_view> fields = fields_of(line);
    if (fields.size() != kActionSize)
      throw std::runtime_error(where + std::to_string(fields.size()));
    Eigen::Vector4d action;
    for (std::size_t i = 0; i < kActionSize; ++i) {
      std::string problem;
      if (!parse_field(fields[i], action[static_cast<Eigen::Index>(i)], problem)) {
        throw std::runtime_error(where + problem);
      }
    }
    actions.push_back(action);
  }
  if (actions.empty()) throw std::runtime_error(name + ": no actions");
  return actions;
}

std::vector<Eigen::Vector4d> read_action_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw std::runtime_error("action file not found or not a file: '" + path + "'");
  }
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error("action file not readable: '" + path + "'");
  std::ostringstream text;
  text << file.rdbuf();
  if (file.bad()) throw std::runtime_error("action file not readable: '" + path + "'");
  return parse_actions(text.str(), path);
}

}  // namespace nsr::cli
