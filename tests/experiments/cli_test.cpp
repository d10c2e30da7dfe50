// Tests of the nsr command line: help, usage errors, the fk numbers, failures and the demo.
// The commands run in-process through nsr::cli::run_nsr with string streams.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "experiments/cli/app.h"
#include "experiments/cli/demo_command.h"
#include "experiments/rendering.h"
#include "tests/experiments/run_in_process.h"

namespace nsr::cli {
namespace {

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

using test_support::run;
using test_support::RunResult;

// The lines of `text` (without their line breaks).
std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) lines.push_back(line);
  return lines;
}

// True when `text` is exactly one line ending in a line break.
bool is_one_line(const std::string& text) {
  return !text.empty() && text.back() == '\n' && std::count(text.begin(), text.end(), '\n') == 1;
}

// The numbers after the label of a line "label v1 v2 ...", checking the label.
std::vector<double> numbers_after(const std::string& line, const std::string& label) {
  std::istringstream stream(line);
  std::string first;
  stream >> first;
  EXPECT_EQ(first, label) << line;
  std::vector<double> values;
  for (double v; stream >> v;) values.push_back(v);
  return values;
}

// ---------------------------------------------------------------------------------------------
// Help
// ---------------------------------------------------------------------------------------------

TEST(CliTest, HelpExitsZeroAndListsCommands) {
  const RunResult result = run({"--help"});
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_NE(result.out.find("fk"), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("demo"), std::string::npos) << result.out;
  // The commands that need rendering are listed also in a build without it.
  EXPECT_NE(result.out.find("snapshot"), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("render"), std::string::npos) << result.out;
  EXPECT_TRUE(result.err.empty()) << result.err;
}

TEST(CliTest, CommandHelpExitsZeroAndListsOptions) {
  const RunResult fk = run({"fk", "--help"});
  EXPECT_EQ(fk.exit_code, 0);
  EXPECT_NE(fk.out.find("--joints"), std::string::npos) << fk.out;
  EXPECT_NE(fk.out.find("--base"), std::string::npos) << fk.out;

  const RunResult demo = run({"demo", "--help"});
  EXPECT_EQ(demo.exit_code, 0);
  EXPECT_NE(demo.out.find("--steps-per-leg"), std::string::npos) << demo.out;
}

// nsr --version: one line with the version, the commit fixed at build time (12 hex digits, or
// "unknown" outside a git checkout; "(dirty)" when tracked files differed), the build type, the
// instruction set and whether the build has rendering (NSR_WITH_RENDER).
TEST(CliTest, VersionNamesCommitBuildTypeInstructionSetAndRendering) {
  const RunResult result = run({"--version"});
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_TRUE(result.err.empty()) << result.err;
  const std::string& text = result.out;
  ASSERT_EQ(text.rfind("nsr-bullet 0.1.0, commit ", 0), 0u) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  const std::string commit = text.substr(25, text.find_first_of(" ,", 25) - 25);
  EXPECT_TRUE(
      commit == "unknown" ||
      (commit.size() == 12 && commit.find_first_not_of("0123456789abcdef") == std::string::npos))
      << text;
  EXPECT_NE(text.find(", x86-64"), std::string::npos) << text;  // after the build type
  const std::string rendering = NSR_WITH_RENDER ? "), rendering: yes\n" : "), rendering: no\n";
  EXPECT_TRUE(text.ends_with(rendering)) << text;
}

TEST(CliTest, NoCommandPrintsHelpAndFails) {
  const RunResult result = run({});
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.err.find("fk"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("demo"), std::string::npos) << result.err;
}

// ---------------------------------------------------------------------------------------------
// Usage errors
// ---------------------------------------------------------------------------------------------

TEST(CliTest, UnknownCommandIsOneLineExitTwo) {
  const RunResult result = run({"foo"});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_TRUE(is_one_line(result.err)) << result.err;
  EXPECT_EQ(result.err.rfind("nsr: error: unknown command 'foo'", 0), 0u) << result.err;
  EXPECT_TRUE(result.out.empty()) << result.out;
}

TEST(CliTest, UnknownFlagIsOneLineExitTwo) {
  const RunResult result = run({"fk", "--joints", "0,0,0,0,0,0,0", "--bogus"});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_TRUE(is_one_line(result.err)) << result.err;
  EXPECT_EQ(result.err.rfind("nsr fk: error:", 0), 0u) << result.err;
  EXPECT_NE(result.err.find("--bogus"), std::string::npos) << result.err;
}

TEST(CliTest, MissingJointsIsOneLineExitTwo) {
  const RunResult result = run({"fk"});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_TRUE(is_one_line(result.err)) << result.err;
  EXPECT_NE(result.err.find("--joints"), std::string::npos) << result.err;
}

TEST(CliTest, WrongJointCountIsOneLine) {
  const RunResult result = run({"fk", "--joints", "0,0,0"});
  EXPECT_NE(result.exit_code, 0);
  EXPECT_TRUE(is_one_line(result.err)) << result.err;
  EXPECT_EQ(result.err, "nsr fk: error: --joints: expected 7 comma-separated numbers, got 3\n");
  EXPECT_TRUE(result.out.empty()) << result.out;
}

TEST(CliTest, NonNumericJointIsOneLine) {
  const RunResult result = run({"fk", "--joints", "0,0,zero,0,0,0,0"});
  EXPECT_NE(result.exit_code, 0);
  EXPECT_TRUE(is_one_line(result.err)) << result.err;
  EXPECT_NE(result.err.find("--joints"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("zero"), std::string::npos) << result.err;
}

TEST(CliTest, MalformedBaseAndTorsoAreOneLine) {
  for (const auto& args :
       std::vector<std::vector<std::string>>{{"fk", "--joints", "0,0,0,0,0,0,0", "--base", "1,2"},
                                             {"fk", "--joints", "0,0,0,0,0,0,0", "--torso", "high"},
                                             {"fk", "--joints", "0,0,0,0,0,0,nan"}}) {
    const RunResult result = run(args);
    EXPECT_EQ(result.exit_code, 2) << args.back();
    EXPECT_TRUE(is_one_line(result.err)) << result.err;
  }
}

TEST(CliTest, BadStepsPerLegIsOneLine) {
  for (const std::string value : {"0", "-3", "two", "1.5"}) {
    const RunResult result = run({"demo", "--steps-per-leg", value});
    EXPECT_EQ(result.exit_code, 2) << value;
    EXPECT_TRUE(is_one_line(result.err)) << result.err;
    EXPECT_NE(result.err.find("--steps-per-leg"), std::string::npos) << result.err;
  }
}

// ---------------------------------------------------------------------------------------------
// Failures of the library
// ---------------------------------------------------------------------------------------------

TEST(CliTest, MissingUrdfIsOneLineExitOne) {
  const std::string missing =
      (std::filesystem::temp_directory_path() / "nsr_cli_test_no_such_robot.urdf").string();
  const RunResult result = run({"fk", "--joints", "0,0,0,0,0,0,0", "--urdf", missing});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_TRUE(is_one_line(result.err)) << result.err;
  EXPECT_EQ(result.err.rfind("nsr fk: error:", 0), 0u) << result.err;
  EXPECT_NE(result.err.find(missing), std::string::npos) << result.err;
  EXPECT_TRUE(result.out.empty()) << result.out;
}

// ---------------------------------------------------------------------------------------------
// fk
// ---------------------------------------------------------------------------------------------

// The zero arm pose with the Reach base position: gripper_link and grip straight ahead of the
// shoulder, gripper frame aligned with the world.
TEST(CliTest, FkAtZeroJointsMatchesBenchmark) {
  const RunResult result = run({"fk", "--joints", "0,0,0,0,0,0,0", "--base", "0.2869,0.2641,0"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::vector<std::string> lines = lines_of(result.out);
  ASSERT_EQ(lines.size(), 2u) << result.out;

  const std::vector<double> gripper = numbers_after(lines[0], "gripper_link");
  ASSERT_EQ(gripper.size(), 7u) << lines[0];
  constexpr double kPositionTol_m = 1e-3;
  EXPECT_NEAR(gripper[0], 1.41500, kPositionTol_m);
  EXPECT_NEAR(gripper[1], 0.26410, kPositionTol_m);
  EXPECT_NEAR(gripper[2], 0.78601, kPositionTol_m);
  constexpr double kQuatTol = 1e-3;
  EXPECT_NEAR(gripper[3], 1.0, kQuatTol);
  EXPECT_NEAR(gripper[4], 0.0, kQuatTol);
  EXPECT_NEAR(gripper[5], 0.0, kQuatTol);
  EXPECT_NEAR(gripper[6], 0.0, kQuatTol);

  const std::vector<double> grip = numbers_after(lines[1], "grip");
  ASSERT_EQ(grip.size(), 3u) << lines[1];
  EXPECT_NEAR(grip[0], 1.43500, kPositionTol_m);
  EXPECT_NEAR(grip[1], 0.26410, kPositionTol_m);
  EXPECT_NEAR(grip[2], 0.78601, kPositionTol_m);
}

// Six decimals and a non-negative QW on every line.
TEST(CliTest, FkPrintsSixDecimalsAndPositiveQw) {
  const RunResult result = run({"fk", "--joints", "0.3,-0.5,1.0,1.2,-2.0,0.8,2.9"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::vector<std::string> lines = lines_of(result.out);
  ASSERT_EQ(lines.size(), 2u) << result.out;
  for (const std::string& line : lines) {
    std::istringstream stream(line);
    std::string token;
    stream >> token;  // label
    while (stream >> token) {
      const auto dot = token.find('.');
      ASSERT_NE(dot, std::string::npos) << line;
      EXPECT_EQ(token.size() - dot - 1, 6u) << token;
    }
  }
  const std::vector<double> gripper = numbers_after(lines[0], "gripper_link");
  ASSERT_EQ(gripper.size(), 7u);
  EXPECT_GE(gripper[3], 0.0);
  const double norm = gripper[3] * gripper[3] + gripper[4] * gripper[4] + gripper[5] * gripper[5] +
                      gripper[6] * gripper[6];
  EXPECT_NEAR(norm, 1.0, 1e-5);
}

// ---------------------------------------------------------------------------------------------
// demo
// ---------------------------------------------------------------------------------------------

// A short demo: header, one line per env step, summary; the gripper goes down in the -z leg.
TEST(CliTest, ShortDemoPrintsOneLinePerStep) {
  const RunResult result = run({"demo", "--steps-per-leg", "1"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const std::vector<std::string> lines = lines_of(result.out);
  const int env_steps = 5 * 1 + kDemoDownSteps + 2 * kDemoFingerSteps;
  ASSERT_EQ(static_cast<int>(lines.size()), 1 + env_steps + 1) << result.out;
  EXPECT_NE(lines.front().find("grip_x"), std::string::npos) << lines.front();
  EXPECT_EQ(lines.back().rfind("final grip", 0), 0u) << lines.back();

  // Lines 1..4 are +x, +y, -x, -y; then 12 lines of -z.
  auto z_of = [&](int line) {
    std::istringstream stream(lines[line]);
    int step = 0;
    std::string leg;
    double x = 0, y = 0, z = 0;
    stream >> step >> leg >> x >> y >> z;
    EXPECT_EQ(step, line) << lines[line];
    return z;
  };
  EXPECT_LT(z_of(4 + kDemoDownSteps), z_of(4) - 0.05) << result.out;
}

}  // namespace
}  // namespace nsr::cli
