// Speed of the simulated Fetch: one physics substep and one env step (20 substeps) with the
// robot, the table and a free 5 cm cube, under random actions with a reset every 50 steps. The
// ratio to MuJoCo is task_step_bench's (the tasks' own scenes, against MuJoCo measured on the
// same machine).
//
//   ./build/bench/env_step_bench            (or --benchmark_filter=EnvStep)

#include <benchmark/benchmark.h>

#include <random>

#include "sim/fetch_robot.h"
#include "sim/physics_world.h"
#include "sim/robot_model.h"

namespace {

using nsr::sim::BodyHandle;
using nsr::sim::FetchRobot;
using nsr::sim::FetchRobotOptions;
using nsr::sim::JointState;
using nsr::sim::PhysicsWorld;

// The Push scene: floor, table, a 2 kg cube and the robot after the benchmark's setup.
struct PushScene {
  PushScene() : robot(world, options()) {
    world.add_ground_plane(0.0);
    world.add_static_box({1.3, 0.75, 0.2}, {0.25, 0.35, 0.2});
    Eigen::Isometry3d X_WCube = Eigen::Isometry3d::Identity();
    X_WCube.translation() = Eigen::Vector3d(1.25, 0.53, 0.425);
    cube = world.add_free_box(X_WCube, Eigen::Vector3d::Constant(0.025), 2.0);
    robot.setup(0.0);  // Push: gripper_extra_height 0
    initial_joints = robot.model().joint_state();
    initial_cube = world.body_pose(cube);
  }
  static FetchRobotOptions options() {
    FetchRobotOptions o;
    o.block_gripper = true;
    return o;
  }
  // Back to the post-setup state, the cube moved next to the gripper.
  void reset(std::mt19937_64& rng) {
    robot.model().set_joint_state(initial_joints);
    robot.set_action(Eigen::Vector4d::Zero());
    std::uniform_real_distribution<double> offset(-0.15, 0.15);
    Eigen::Isometry3d X = initial_cube;
    X.translation().x() = 1.348 + offset(rng);
    X.translation().y() = 0.749 + offset(rng);
    world.set_body_pose(cube, X);
    world.reset_collision_state();
  }
  PhysicsWorld world;
  FetchRobot robot;
  BodyHandle cube;
  JointState initial_joints;
  Eigen::Isometry3d initial_cube;
};

Eigen::Vector4d random_action(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  return {uniform(rng), uniform(rng), uniform(rng), uniform(rng)};
}

// One physics substep (the action changes every 20 substeps, a reset every 1000).
void BM_PhysicsSubstep(benchmark::State& state) {
  PushScene scene;
  std::mt19937_64 rng(1);
  long substep = 0;
  long contacts = 0;
  for (auto _ : state) {
    if (substep % 1000 == 0) scene.reset(rng);
    if (substep % FetchRobot::kSubstepsPerEnvStep == 0) scene.robot.set_action(random_action(rng));
    scene.world.step(1);
    contacts += scene.world.contact_point_count();
    ++substep;
  }
  state.counters["substeps_per_s"] = benchmark::Counter(substep, benchmark::Counter::kIsRate);
  state.counters["us_per_substep"] =
      benchmark::Counter(substep * 1e-6, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["contacts_per_substep"] = double(contacts) / double(substep);
}
BENCHMARK(BM_PhysicsSubstep)->Unit(benchmark::kMicrosecond)->MinTime(2.0);

// One env step: action, 20 substeps, step callback, the grip and cube state read back; a reset
// every 50 steps is included in the time, as in the MuJoCo baseline.
void BM_EnvStep(benchmark::State& state) {
  PushScene scene;
  std::mt19937_64 rng(2);
  long steps = 0;
  double checksum = 0.0;
  for (auto _ : state) {
    if (steps % 50 == 0) scene.reset(rng);
    scene.robot.step(random_action(rng));
    checksum += scene.robot.p_WGrip().x() + scene.robot.v_WGrip().x() +
                scene.world.body_pose(scene.cube).translation().x();
    ++steps;
  }
  benchmark::DoNotOptimize(checksum);
  state.counters["env_steps_per_s"] = benchmark::Counter(steps, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EnvStep)->Unit(benchmark::kMicrosecond)->MinTime(3.0);

}  // namespace

BENCHMARK_MAIN();
