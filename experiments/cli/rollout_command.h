#pragma once
// `nsr rollout`: runs episodes of a Fetch task with a policy (scripted, random, zero) or a
// replayed action file, optionally writes every state to a CSV, and prints the success rate.

#include <iosfwd>
#include <optional>
#include <string>

namespace CLI {
class App;
}  // namespace CLI

namespace nsr::cli {

// ---------------------------------------------------------------------------------------------
// Arguments
// ---------------------------------------------------------------------------------------------

// The option values of `nsr rollout` as typed on the command line; checked by
// run_rollout_command. An empty optional is an option that was not given.
struct RolloutArguments {
  std::string env;                        // --env ID (FetchReach, FetchPushDense, ...)
  std::string seed = "0";                 // --seed S (episode e is reset with seed S + e)
  std::string episodes = "1";             // --episodes N
  std::optional<std::string> policy;      // --policy scripted|random|zero (default scripted)
  std::optional<std::string> actions;     // --actions FILE (replayed in every episode)
  std::optional<std::string> object_xy;   // --object-xy X,Y (m, replaces the sampled object xy)
  std::optional<std::string> goal;        // --goal X,Y,Z (m, replaces the sampled goal)
  std::optional<std::string> gripper_xy;  // --gripper-xy X,Y (m, every episode's grip start)
  std::optional<std::string> out;         // --out FILE.csv (every state of every episode)
  bool verbose = false;                   // --verbose (one summary line per episode on stderr)
  bool approximate_joints = false;        // --approximate-joints (FetchRobotOptions' option)
};

// ---------------------------------------------------------------------------------------------
// Command
// ---------------------------------------------------------------------------------------------

// Largest accepted --episodes.
inline constexpr int kMaxRolloutEpisodes = 100000;

// The header line of the rollout CSV (without the line break).
inline constexpr const char* kRolloutCsvHeader =
    "episode,t,grip_x,grip_y,grip_z,obj_x,obj_y,obj_z,obj_qw,obj_qx,obj_qy,obj_qz,finger_r,"
    "finger_l,goal_x,goal_y,goal_z,reward,is_success";

// Adds the `rollout` subcommand to `app`, binding its options to `args` (which must outlive
// `app`).
CLI::App* add_rollout_command(CLI::App& app, RolloutArguments& args);

// Runs `nsr rollout`. Every value and the action file are checked before anything runs. Each
// episode runs the env's max_episode_steps steps, or as many as the action file has actions.
// Writes the CSV (kRolloutCsvHeader; one row per state, t = 0 after reset; object columns nan
// without an object) through a temporary file, so a failure leaves --out untouched, then prints
// "success_rate: X" (fraction of episodes whose last step succeeded, 4 decimals) to `out`, and
// with --verbose one line per episode to `err`. Throws UsageError on malformed or conflicting
// values and std::runtime_error (or the library's exceptions) on failure. Returns 0.
int run_rollout_command(const RolloutArguments& args, std::ostream& out, std::ostream& err);

}  // namespace nsr::cli
