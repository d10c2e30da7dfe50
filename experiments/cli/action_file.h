#pragma once
// Action files of `nsr rollout --actions`: one 4-D action per line, read and checked as a whole
// before anything runs.
//
// Format: four numbers per line, separated by blanks (spaces, tabs) or by commas; `#` starts a
// comment (whole line or trailing); blank and comment-only lines are skipped.

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace nsr::cli {

// Parses the text of an action file; `name` (the file's path) prefixes every error. Throws
// std::runtime_error "NAME:LINE: expected 4 numbers, got ..." on a bad line (wrong count,
// non-number, NaN or infinity) and "NAME: no actions" when no line holds an action.
std::vector<Eigen::Vector4d> parse_actions(std::string_view text, const std::string& name);

// Reads and parses the action file at `path` (see parse_actions). Throws std::runtime_error
// naming the file when it cannot be read.
std::vector<Eigen::Vector4d> read_action_file(const std::string& path);

}  // namespace nsr::cli
