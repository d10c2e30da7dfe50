// Tests of the action-file parser of `nsr rollout --actions`: separators, comments, blank
// lines, and one-line errors naming the file and line.

#include "experiments/cli/action_file.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace nsr::cli {
namespace {

// The message of the std::runtime_error that parse_actions throws on `text`.
std::string parse_error(const std::string& text) {
  try {
    parse_actions(text, "f.actions");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for: " << text;
  return {};
}

TEST(ActionFileTest, AcceptsBlanksTabsCommasAndComments) {
  const auto actions = parse_actions(
      "# header\n\n1 2 3 4\n0.5\t-0.5\t+1\t1e-1  # trailing\n 1, 2 ,3,4\r\n   \n-0 0 0 0", "f");
  ASSERT_EQ(actions.size(), 4u);
  EXPECT_EQ(actions[0], Eigen::Vector4d(1, 2, 3, 4));
  EXPECT_EQ(actions[1], Eigen::Vector4d(0.5, -0.5, 1, 0.1));
  EXPECT_EQ(actions[2], Eigen::Vector4d(1, 2, 3, 4));
  EXPECT_EQ(actions[3], Eigen::Vector4d::Zero());
}

TEST(ActionFileTest, BadLinesNameFileAndLine) {
  EXPECT_EQ(parse_error("0 0 0 0\n1 2 3\n"), "f.actions:2: expected 4 numbers, got 3");
  EXPECT_EQ(parse_error("1 2 3 4 5"), "f.actions:1: expected 4 numbers, got 5");
  EXPECT_EQ(parse_error("\n\n1 x 3 4"), "f.actions:3: expected 4 numbers, got 'x' (not a number)");
  EXPECT_EQ(parse_error("1,,3,4"), "f.actions:1: expected 4 numbers, got an empty field");
  EXPECT_EQ(parse_error("1 2 3 nan"),
            "f.actions:1: expected 4 numbers, got 'nan' (not a finite number)");
  EXPECT_EQ(parse_error("1 2 inf 4"),
            "f.actions:1: expected 4 numbers, got 'inf' (not a finite number)");
  EXPECT_EQ(parse_error("1 2 3 1e999"),
            "f.actions:1: expected 4 numbers, got '1e999' (not a finite number)");
  EXPECT_EQ(parse_error("1 2 3 +-4"), "f.actions:1: expected 4 numbers, got '+-4' (not a number)");
}

TEST(ActionFileTest, NoActionsIsAnError) {
  EXPECT_EQ(parse_error(""), "f.actions: no actions");
  EXPECT_EQ(parse_error("# nothing\n\n  \n"), "f.actions: no actions");
}

TEST(ActionFileTest, MissingFileIsNamed) {
  try {
    read_action_file("tests/data/actions/no_such_file.actions");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_file.actions"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace nsr::cli
