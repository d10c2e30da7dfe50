// Replays MuJoCo 2.2.2 reference traces (tests/data/mujoco_traces/: runs of MuJoCo 2.2.2 on the
// Gymnasium-Robotics Fetch scenes, recorded with a MuJoCo harness outside this repository and
// copied as numbers) in the Bullet tasks and compares the paths: the grip point after reset and
// after every action, and for the object tasks the object's final position. Each replay starts
// from the env's own setup, as MuJoCo's trace does from MuJoCo's: the same actions, goal and
// object xy, no other override.
//
// The bounds are the project's fidelity target for the contact model: mean grip distance <= 5 mm,
// max <= 15 mm, final object within 15 mm. The traces that do not meet all of them yet are held to
// what they reach (ReplayBounds below; docs/physics.md reports every trace's figures).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "sim/fetch_env.h"

namespace nsr::sim {
namespace {

// A trace's bounds (m).
struct ReplayBounds {
  double mean_grip = 0.005;
  double max_grip = 0.015;
  double final_object = 0.015;
};

const std::string kTraceDir = std::string(NSR_TEST_DATA_DIR) + "/mujoco_traces/";

// One trace file: "# key values..." header lines and rows
// `step grip_x grip_y grip_z obj_x obj_y obj_z r_finger l_finger` (nan object for Reach).
struct Trace {
  std::map<std::string, std::vector<double>> header;
  std::vector<Eigen::Vector3d> grip, object;
  std::vector<Eigen::Vector2d> fingers;
};

std::vector<double> parse_numbers(std::istringstream& in) {
  std::vector<double> values;
  std::string token;
  while (in >> token) {
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0') return values;  // not a number: stop
    values.push_back(v);
  }
  return values;
}

Trace read_trace(const std::string& path) {
  std::ifstream file(path);
  EXPECT_TRUE(file.good()) << "cannot open " << path;
  Trace trace;
  std::string line;
  while (std::getline(file, line)) {
    if (line.empty()) continue;
    if (line[0] == '#') {
      std::istringstream in(line.substr(1));
      std::string key;
      if (in >> key) {
        std::vector<double> values = parse_numbers(in);
        if (!values.empty()) trace.header[key] = values;
      }
      continue;
    }
    std::istringstream in(line);
    const std::vector<double> v = parse_numbers(in);
    EXPECT_EQ(v.size(), 9u) << path << ": bad row '" << line << "'";
    if (v.size() != 9) continue;
    EXPECT_EQ(int(v[0]), int(trace.grip.size())) << path << ": rows out of order";
    trace.grip.emplace_back(v[1], v[2], v[3]);
    trace.object.emplace_back(v[4], v[5], v[6]);
    trace.fingers.emplace_back(v[7], v[8]);
  }
  return trace;
}

std::vector<Eigen::Vector4d> read_actions(const std::string& path) {
  std::ifstream file(path);
  EXPECT_TRUE(file.good()) << "cannot open " << path;
  std::vector<Eigen::Vector4d> actions;
  std::string line;
  while (std::getline(file, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    const std::vector<double> v = parse_numbers(in);
    EXPECT_EQ(v.size(), 4u) << path << ": bad action '" << line << "'";
    if (v.size() == 4) actions.emplace_back(v[0], v[1], v[2], v[3]);
  }
  return actions;
}

Eigen::Vector3d header_vector3(const Trace& trace, const std::string& key) {
  const auto it = trace.header.find(key);
  EXPECT_TRUE(it != trace.header.end() && it->second.size() >= 3) << "header '" << key << "'";
  if (it == trace.header.end() || it->second.size() < 3) return Eigen::Vector3d::Zero();
  return {it->second[0], it->second[1], it->second[2]};
}

// The replay of one trace and its errors against MuJoCo.
struct Replay {
  std::vector<double> grip_error, object_error;  // per row (0 = after reset)
  double mean_grip = 0.0, max_grip = 0.0;
  double mean_grip_from_start = 0.0;  // the path relative to its start (the setup's offset out)
  int max_grip_row = 0;
  double final_object = 0.0;  // the object's final position (x, y and z)
};

Replay replay(const std::string& id, const std::string& name, const ReplayBounds& bounds) {
  const Trace trace = read_trace(kTraceDir + name + ".trace");
  const std::vector<Eigen::Vector4d> actions = read_actions(kTraceDir + name + ".actions");
  Replay r;
  EXPECT_EQ(trace.grip.size(), actions.size() + 1) << name << ": rows vs actions";
  if (trace.grip.size() != actions.size() + 1 || actions.empty()) return r;

  std::unique_ptr<FetchEnv> env = make_fetch_env(id);
  ResetOverrides overrides;
  overrides.goal = header_vector3(trace, "goal");
  const bool has_object = env->config().has_object;
  if (has_object) {
    const auto it = trace.header.find("object_xy");
    EXPECT_TRUE(it != trace.header.end() && it->second.size() == 2) << name << ": object_xy";
    if (it != trace.header.end() && it->second.size() == 2)
      overrides.object_xy = Eigen::Vector2d(it->second[0], it->second[1]);
  }
  env->reset(std::uint64_t{0}, overrides);

  std::vector<Eigen::Vector3d> grip{env->robot().p_WGrip()};
  std::vector<Eigen::Vector3d> object{env->X_WObject().translation()};
  for (const Eigen::Vector4d& a : actions) {
    env->step(a);
    grip.push_back(env->robot().p_WGrip());
    object.push_back(env->X_WObject().translation());
  }
  for (size_t k = 0; k < grip.size(); ++k) {
    r.grip_error.push_back((grip[k] - trace.grip[k]).norm());
    r.object_error.push_back(has_object ? (object[k] - trace.object[k]).norm() : 0.0);
    r.mean_grip += r.grip_error.back();
    if (r.grip_error.back() > r.max_grip) {
      r.max_grip = r.grip_error.back();
      r.max_grip_row = int(k);
    }
  }
  r.mean_grip /= double(grip.size());
  // The same with the row-0 offset (what remains of the setups' difference) taken out: how
  // closely the steps follow MuJoCo's from where each simulator started.
  double mean_relative = 0.0;
  for (size_t k = 0; k < grip.size(); ++k)
    mean_relative += ((grip[k] - grip[0]) - (trace.grip[k] - trace.grip[0])).norm();
  mean_relative /= double(grip.size());
  r.mean_grip_from_start = mean_relative;
  if (has_object) r.final_object = (object.back() - trace.object.back()).norm();

  // The report: summary, where the path first departs, and the rows.
  auto first_above = [&](const std::vector<double>& e, double threshold) {
    for (size_t k = 0; k < e.size(); ++k)
      if (e[k] > threshold) return int(k);
    return -1;
  };
  std::cout << std::fixed << std::setprecision(2) << name << " (" << id << ", " << actions.size()
            << " actions): grip error mean " << 1000 * r.mean_grip << " mm, max "
            << 1000 * r.max_grip << " mm at row " << r.max_grip_row
            << "; first row above 5 mm: " << first_above(r.grip_error, 0.005)
            << ", above 1 cm: " << first_above(r.grip_error, 0.01) << "; row-0 offset "
            << 1000 * r.grip_error[0] << " mm, mean with it removed " << 1000 * mean_relative
            << " mm";
  if (has_object)
    std::cout << "; final object error " << 1000 * r.final_object
              << " mm; first row with object error above 5 mm: "
              << first_above(r.object_error, 0.005);
  std::cout << "\n";
  const bool failed = r.mean_grip > bounds.mean_grip || r.max_grip > bounds.max_grip ||
                      r.final_object > bounds.final_object;
  if (failed || std::getenv("NSR_TRACE_ROWS")) {
    std::cout << "  row  grip_err_mm  bullet_grip                  mujoco_grip"
              << (has_object ? "                  obj_err_mm  bullet_obj                  "
                               "mujoco_obj"
                             : "")
              << "\n";
    std::cout << std::setprecision(4);
    for (size_t k = 0; k < grip.size(); ++k) {
      std::cout << "  " << std::setw(3) << k << "  " << std::setw(8) << 1000 * r.grip_error[k]
                << "  " << grip[k].transpose() << "  " << trace.grip[k].transpose();
      if (has_object)
        std::cout << "  " << std::setw(8) << 1000 * r.object_error[k] << "  "
                  << object[k].transpose() << "  " << trace.object[k].transpose();
      std::cout << "\n";
    }
  }
  std::cout.unsetf(std::ios::fixed);
  return r;
}

// Every trace with its bounds. Where a trace does not meet the fidelity target yet (mean 5 mm,
// max 15 mm, object 15 mm) it is held to what it reaches, with the reason.
struct TraceCase {
  std::string name;
  std::string id;
  ReplayBounds bounds;
  std::string why;  // where a bound is looser than the target's, or tighter for the demos
};

const std::vector<TraceCase> kTraces = {
    {"reach_demo",
     "FetchReach",
     {0.00005, 0.00005, 0.015},
     "free space: below 0.005 mm on average and at worst with the MJCF's rounded joint origins "
     "(0.10 mm with the URDF's, 0.45 mm with 10 sequential-impulse sweeps instead of the Newton "
     "solve)"},
    {"push_demo",
     "FetchPush",
     {0.0003, 0.0005, 0.004},
     "0.08 mm mean, 0.17 mm at worst, block 1.4 mm, decided in the push's impact (0.12 / 0.14 / "
     "0.43 mm with the URDF's joint origins and damping on the start velocity; 0.24 / 0.28 / 1.5 "
     "mm while the blocked fingers were welded)"},
    {"slide_demo_b",
     "FetchSlide",
     {0.0005, 0.0008, 0.05},
     "0.16 mm mean, 0.24 mm at worst; the puck ends 21.5 mm off: it follows MuJoCo's to 0.4 mm "
     "through the launch and the slide, then its creep on its rim is chaotic (MuJoCo's own puck "
     "ends a median 17 mm and up to 31 mm elsewhere when one action of the pusher's approach "
     "changes by 1e-6, docs/physics.md)"},
    {"reach_random_301",
     "FetchReach",
     {0.00005, 0.00005, 0.015},
     "uniform random actions, fingers on and off the table, shoulder_lift past its limit as far "
     "as MuJoCo's soft limit lets it: 0.01 mm at worst (0.10 mm with the URDF's joint origins, "
     "0.62 / 3.1 mm while the blocked fingers were welded, 10.4 / 18.3 mm with rigid contacts "
     "and hard limits)"},
    {"push_random_302",
     "FetchPush",
     {0.0001, 0.0001, 0.001},
     "0.02 mm mean and at worst, the block 0.20 mm off (0.12 / 0.12 / 0.40 mm with the URDF's "
     "joint origins, 3.5 / 5.9 / 27 mm while the blocked fingers were welded)"},
    {"pick_random_303",
     "FetchPickAndPlace",
     {0.003, 0.005, 0.015},
     "1.95 mm mean, 3.9 mm at worst (3.2 / 6.5 mm before the mocap re-anchored at the stale "
     "gripper pose as the benchmark's), at the edge of the workspace: shoulder_lift past its "
     "limit as far as MuJoCo's soft limit lets it (12.3 and 22.7 mm with a hard limit)"},
};

// How GoogleTest names a case in its output.
void PrintTo(const TraceCase& c, std::ostream* out) { *out << c.name; }

class MujocoTrace : public ::testing::TestWithParam<TraceCase> {};

TEST(MujocoTraceData, FilesAreTheProjectsOwn) {
  // The numbers come from tests/data, never from outside the repository.
  EXPECT_EQ(kTraceDir.find("shared"), std::string::npos) << kTraceDir;
  for (const TraceCase& c : kTraces) {
    const Trace trace = read_trace(kTraceDir + c.name + ".trace");
    EXPECT_GT(trace.grip.size(), 50u) << c.name;
    EXPECT_EQ(read_actions(kTraceDir + c.name + ".actions").size() + 1, trace.grip.size())
        << c.name;
  }
}

TEST_P(MujocoTrace, ReplayFromTheEnvsOwnStartFollowsMujoco) {
  const TraceCase& c = GetParam();
  SCOPED_TRACE(c.name + ": " + c.why);
  const Replay r = replay(c.id, c.name, c.bounds);
  ASSERT_FALSE(r.grip_error.empty());
  EXPECT_LE(r.mean_grip, c.bounds.mean_grip);
  EXPECT_LE(r.max_grip, c.bounds.max_grip) << "at row " << r.max_grip_row;
  EXPECT_LE(r.final_object, c.bounds.final_object);
}

// The Slide launch and slide: the puck rocks on its rim and creeps until the fingers strike it at
// step 19 (MuJoCo's MPR contacts, their round-wall normals sending it sideways as MuJoCo's), then
// slides 27 cm by step 34. Its rocking is MuJoCo's from the setup on (the MJCF's start, half-sunk;
// MuJoCo's damping of the free joint), so it creeps with MuJoCo's to within 1 um before the strike
// and is 0.4 mm off after the slide (1 mm allowed); it departs in the chaotic creep after it.
TEST(MujocoTraceSlide, PuckFollowsMujocoThroughTheLaunchAndTheSlide) {
  const TraceCase& c = kTraces[2];
  ASSERT_EQ(c.name, "slide_demo_b");
  const Replay r = replay(c.id, c.name, c.bounds);
  ASSERT_GT(r.object_error.size(), 35u);
  for (std::size_t k = 0; k < 19; ++k) EXPECT_LT(r.object_error[k], 0.00002) << "row " << k;
  for (std::size_t k = 19; k <= 34; ++k) EXPECT_LT(r.object_error[k], 0.001) << "row " << k;
}

INSTANTIATE_TEST_SUITE_P(SharedTraces, MujocoTrace, ::testing::ValuesIn(kTraces),
                         [](const ::testing::TestParamInfo<TraceCase>& info) {
                           return info.param.name;
                         });

}  // namespace
}  // namespace nsr::sim
