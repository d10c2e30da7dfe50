// `nsr rollout`: episodes of a Fetch task with a policy or a replayed action file (see
// rollout_command.h).

#include "experiments/cli/rollout_command.h"

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <memory>
#include <ostream>
#include <random>
#include <stdexcept>
#include <vector>

#include "experiments/cli/action_file.h"
#include "experiments/cli/arguments.h"
#include "io/atomic_file_writer.h"
#include "rl/goal_env.h"
#include "sim/fetch_env.h"
#include "sim/fetch_task.h"
#include "sim/scripted_policy.h"

namespace nsr::cli {
namespace {

// ---------------------------------------------------------------------------------------------
// Checked arguments
// ---------------------------------------------------------------------------------------------

// Where the actions of an episode come from.
enum class PolicyKind { kScripted, kRandom, kZero, kReplay };

// The task id `id`, checked against the known ids; throws UsageError listing them.
sim::FetchTaskConfig task_config(const std::string& id) {
  const std::vector<std::string> ids = sim::FetchTaskConfig::ids();
  if (std::find(ids.begin(), ids.end(), id) == ids.end()) {
    std::string list;
    for (const std::string& known : ids) list += (list.empty() ? "" : ", ") + known;
    throw UsageError("--env: unknown environment '" + id + "' (expected one of " + list + ")");
  }
  return sim::FetchTaskConfig::from_id(id);
}

// The policy of the command line; throws UsageError on an unknown name or --policy with
// --actions.
PolicyKind policy_kind(const RolloutArguments& args) {
  if (args.actions) {
    if (args.policy) throw UsageError("--policy cannot be combined with --actions");
    return PolicyKind::kReplay;
  }
  const std::string name = args.policy.value_or("scripted");
  if (name == "scripted") return PolicyKind::kScripted;
  if (name == "random") return PolicyKind::kRandom;
  if (name == "zero") return PolicyKind::kZero;
  throw UsageError("--policy: expected scripted, random or zero, got '" + name + "'");
}

// The reset overrides of the command line (--object-xy, --goal, --gripper-xy); throws
// UsageError on malformed values or an object position for a task without an object.
sim::ResetOverrides reset_overrides(const RolloutArguments& args,
                                    const sim::FetchTaskConfig& config) {
  sim::ResetOverrides overrides;
  if (args.object_xy) {
    if (!config.has_object) throw UsageError("--object-xy: " + config.id + " has no object");
    const std::vector<double> xy = parse_number_list("--object-xy", *args.object_xy, 2);
    overrides.object_xy = Eigen::Vector2d(xy[0], xy[1]);
  }
  if (args.goal) {
    const std::vector<double> goal = parse_number_list("--goal", *args.goal, 3);
    overrides.goal = Eigen::Vector3d(goal[0], goal[1], goal[2]);
  }
  if (args.gripper_xy) {
    const std::vector<double> xy = parse_number_list("--gripper-xy", *args.gripper_xy, 2);
    overrides.gripper_xy = Eigen::Vector2d(xy[0], xy[1]);
  }
  return overrides;
}

// ---------------------------------------------------------------------------------------------
// Actions
// ---------------------------------------------------------------------------------------------

// The source of actions: one of the policies or the replayed file.
struct Controller {
  PolicyKind kind = PolicyKind::kScripted;
  std::vector<Eigen::Vector4d> replay;            // kReplay: the file's actions
  std::unique_ptr<sim::ScriptedPolicy> scripted;  // kScripted
  std::mt19937_64 rng;                            // kRandom, reseeded every episode
};

// The controller of `kind` for `config`; reads the action file (kReplay), throws UsageError
// when the task has no scripted policy.
Controller make_controller(PolicyKind kind, const RolloutArguments& args,
                           const sim::FetchTaskConfig& config) {
  Controller controller;
  controller.kind = kind;
  if (kind == PolicyKind::kReplay) controller.replay = read_action_file(*args.actions);
  if (kind == PolicyKind::kScripted) {
    try {
      controller.scripted = sim::make_scripted_policy(config.kind);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--policy scripted: ") + e.what());
    }
  }
  return controller;
}

// Starts an episode reset with `seed`.
void begin_episode(Controller& controller, std::uint64_t seed) {
  if (controller.scripted) controller.scripted->reset();
  controller.rng.seed(seed);
}

// Uniform in [-1, 1), from the top 53 bits of the generator (the same on every platform,
// unlike std::uniform_real_distribution).
double uniform_symmetric(std::mt19937_64& rng) {
  return 2.0 * static_cast<double>(rng() >> 11) * 0x1.0p-53 - 1.0;
}

// The action of step `t` (0-based) for observation `obs`.
Eigen::Vector4d next_action(Controller& controller, int t, const rl::GoalObservation& obs) {
  switch (controller.kind) {
    case PolicyKind::kScripted:
      return controller.scripted->act(obs);
    case PolicyKind::kRandom: {
      Eigen::Vector4d action;
      for (int i = 0; i < 4; ++i) action[i] = uniform_symmetric(controller.rng);
      return action;
    }
    case PolicyKind::kReplay:
      return controller.replay[static_cast<std::size_t>(t)];
    case PolicyKind::kZero:
      break;
  }
  return Eigen::Vector4d::Zero();
}

// ---------------------------------------------------------------------------------------------
// CSV
// ---------------------------------------------------------------------------------------------

// Appends ",value" in the shortest form that reads back to the same double ("nan" for NaN).
void append_number(std::string& row, double value) {
  row.push_back(',');
  if (std::isnan(value)) {
    row += "nan";
    return;
  }
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  row.append(buffer, result.ptr);
}

// Writes the row of the env's current state: step `t` of `episode`.
void write_row(std::ostream& csv, int episode, int t, const sim::FetchEnv& env, double reward,
               double is_success) {
  std::string row = std::to_string(episode) + "," + std::to_string(t);
  const Eigen::Vector3d p_WGrip = env.robot().p_WGrip();
  for (int i = 0; i < 3; ++i) append_number(row, p_WGrip[i]);
  if (env.config().has_object) {
    const Eigen::Isometry3d X_WObject = env.X_WObject();
    Eigen::Quaterniond q(X_WObject.linear());
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    for (int i = 0; i < 3; ++i) append_number(row, X_WObject.translation()[i]);
    for (const double c : {q.w(), q.x(), q.y(), q.z()}) append_number(row, c);
  } else {
    for (int i = 0; i < 7; ++i) append_number(row, std::nan(""));
  }
  const Eigen::Vector2d fingers = env.robot().finger_positions();
  append_number(row, fingers[0]);
  append_number(row, fingers[1]);
  for (int i = 0; i < 3; ++i) append_number(row, env.goal()[i]);
  append_number(row, reward);
  append_number(row, is_success);
  row.push_back('\n');
  csv << row;
}

// ---------------------------------------------------------------------------------------------
// Episodes
// ---------------------------------------------------------------------------------------------

// Runs episode `episode` (reset with `seed`), writing its rows to `csv` when given; returns
// the is_success of its last step.
double run_episode(sim::FetchEnv& env, Controller& controller, const sim::ResetOverrides& overrides,
                   int episode, std::uint64_t seed, std::ostream* csv, std::ostream& err,
                   bool verbose) {
  begin_episode(controller, seed);
  env.reset(seed, overrides);
  double is_success = env.result().is_success;
  if (csv) write_row(*csv, episode, 0, env, env.result().reward, is_success);

  const int steps = controller.kind == PolicyKind::kReplay
                        ? static_cast<int>(controller.replay.size())
                        : env.spec().max_episode_steps;
  for (int t = 0; t < steps; ++t) {
    const Eigen::Vector4d action = next_action(controller, t, env.observation());
    const rl::StepResult& result = env.step(action);
    is_success = result.is_success;
    if (csv) write_row(*csv, episode, t + 1, env, result.reward, is_success);
  }
  if (verbose) {
    const Eigen::VectorXd gap = env.observation().achieved_goal - env.observation().desired_goal;
    err << "episode " << episode << " seed " << seed << ": " << steps << " steps, final distance "
        << gap.norm() << " m, is_success " << is_success << '\n';
  }
  return is_success;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Command
// ---------------------------------------------------------------------------------------------

CLI::App* add_rollout_command(CLI::App& app, RolloutArguments& args) {
  CLI::App* rollout = app.add_subcommand(
      "rollout", "Run episodes of a task with a policy or an action file, write states to a CSV");
  rollout
      ->add_option("--env", args.env,
                   "Task id: FetchReach, FetchPush, FetchPickAndPlace or "
                   "FetchSlide, optionally with the suffix Dense")
      ->type_name("ENV")
      ->required();
  rollout->add_option("--seed", args.seed, "Seed of episode 0; episode e is reset with S + e")
      ->type_name("S")
      ->capture_default_str();
  rollout->add_option("--episodes", args.episodes, "Number of episodes")
      ->type_name("N")
      ->capture_default_str();
  rollout
      ->add_option("--policy", args.policy,
                   "scripted (default), random (uniform in [-1,1]^4) or zero")
      ->type_name("NAME");
  rollout
      ->add_option("--actions", args.actions,
                   "Replay this file (4 numbers a line) in every episode, instead of --policy")
      ->type_name("FILE");
  rollout->add_option("--object-xy", args.object_xy, "Object position instead of the sampled one")
      ->type_name("X,Y");
  rollout->add_option("--goal", args.goal, "Goal instead of the sampled one")->type_name("X,Y,Z");
  rollout
      ->add_option("--gripper-xy", args.gripper_xy,
                   "Start every episode with the grip at this xy (the setup pull run towards it), "
                   "e.g. another simulator's start")
      ->type_name("X,Y");
  rollout->add_option("--out", args.out, "Write every state of every episode to this CSV")
      ->type_name("FILE.csv");
  rollout->add_flag("--verbose", args.verbose, "One summary line per episode on stderr");
  rollout->add_flag("--approximate-joints", args.approximate_joints,
                    "The faster approximate arm model instead of MuJoCo's exact one (armature as "
                    "link inertia, fixed torso and base; docs/physics.md)");
  return rollout;
}

int run_rollout_command(const RolloutArguments& args, std::ostream& out, std::ostream& err) {
  // Check every value and read the action file before building anything.
  sim::FetchTaskConfig config = task_config(args.env);
  config.exact_mujoco_joints = !args.approximate_joints;
  const int seed = parse_integer("--seed", args.seed, 0, INT_MAX);
  const int episodes = parse_integer("--episodes", args.episodes, 1, kMaxRolloutEpisodes);
  const PolicyKind kind = policy_kind(args);
  const sim::ResetOverrides overrides = reset_overrides(args, config);
  Controller controller = make_controller(kind, args, config);
  std::unique_ptr<io::AtomicFileWriter> csv;
  if (args.out) {
    csv = std::make_unique<io::AtomicFileWriter>(*args.out);
    csv->stream() << kRolloutCsvHeader << '\n';
  }

  const auto env = std::make_unique<sim::FetchEnv>(config);
  int successes = 0;
  for (int episode = 0; episode < episodes; ++episode) {
    const std::uint64_t episode_seed = static_cast<std::uint64_t>(seed) + episode;
    const double success = run_episode(*env, controller, overrides, episode, episode_seed,
                                       csv ? &csv->stream() : nullptr, err, args.verbose);
    if (success > 0.5) ++successes;
  }
  if (csv) csv->commit();

  const auto old_flags = out.flags();
  const auto old_precision = out.precision();
  out << "success_rate: " << std::fixed << std::setprecision(4)
      << static_cast<double>(successes) / episodes << '\n';
  out.flags(old_flags);
  out.precision(old_precision);
  return 0;
}

}  // namespace nsr::cli
