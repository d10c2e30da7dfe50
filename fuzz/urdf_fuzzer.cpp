// Fuzz harness of the URDF loader (sim/urdf_loader, urdfdom and the project's checks): feeds
// the input as a URDF file to load_urdf (default options) and, when that loads a robot with the
// Fetch's links, to the Fetch robot (sim/fetch_robot, what `nsr fk --urdf` builds: joint
// overrides, locked joints, excluded pairs), both in a world shared by many inputs (so that
// a failed load that leaves something behind in it shows). libFuzzer's leak check after each
// input is off for this harness (fuzz/urdf.flags): the shared world keeps every loaded shape,
// and the check would scan the heap after nearly every input; leaks are still reported when
// the process ends. Meshes resolve as beside
// robots/fetch.urdf and tests/data/urdf/: <scratch>/meshes holds the test suite's small meshes
// and links to the project's meshes/fetch, each loaded once per process.

#include <algorithm>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "fuzz/fuzz_support.h"
#include "sim/fetch_robot.h"
#include "sim/mesh_library.h"
#include "sim/physics_world.h"
#include "sim/urdf_loader.h"

namespace {

// ---------------------------------------------------------------------------------------------
// The scratch layout
// ---------------------------------------------------------------------------------------------

// Inputs loaded into one world before it is rebuilt.
constexpr int kInputsPerWorld = 200;

// <scratch>/urdf/robot.urdf, the input; its ../meshes/ made on first use.
const std::filesystem::path& urdf_file() {
  static const std::filesystem::path path = [] {
    const std::filesystem::path scratch = nsr::fuzz::scratch_folder();
    for (const char* mesh : {"cube.obj", "garbage.obj", "no_triangles.obj"})
      nsr::fuzz::write_file(scratch / "meshes" / mesh,
                            nsr::fuzz::project_file(std::string("tests/data/meshes/") + mesh));
    std::error_code error;
    std::filesystem::create_directory_symlink(
        std::filesystem::path(NSR_SOURCE_DIR) / "meshes" / "fetch", scratch / "meshes" / "fetch",
        error);
    if (error) nsr::fuzz::finding("cannot link the Fetch meshes: " + error.message());
    return scratch / "urdf" / "robot.urdf";
  }();
  return path;
}

// Whether `model` has the links that the Fetch robot needs before it can be tried.
bool looks_like_a_fetch(const nsr::sim::RobotModel& model) {
  for (const char* link : {"base_link", "torso_lift_link", "gripper_link", "r_gripper_finger_link",
                           "l_gripper_finger_link"})
    if (!model.has_frame(link)) return false;
  return true;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The harness
// ---------------------------------------------------------------------------------------------

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  nsr::fuzz::write_file(urdf_file(), nsr::fuzz::as_text(data, size));
  static nsr::sim::MeshLibrary meshes;  // each mesh read once per process
  // One world for many inputs (a Bullet world takes 54 ms to build under ASan): a model removes
  // its bodies from it when destroyed; the world keeps the shapes, so it is rebuilt every
  // kInputsPerWorld inputs.
  static std::unique_ptr<nsr::sim::PhysicsWorld> shared_world;
  static int inputs_in_world = 0;
  if (!shared_world || ++inputs_in_world == kInputsPerWorld) {
    shared_world.reset();
    shared_world = std::make_unique<nsr::sim::PhysicsWorld>();
    inputs_in_world = 0;
  }
  nsr::sim::PhysicsWorld& world = *shared_world;
  bool fetch_like = false;
  try {
    const std::unique_ptr<nsr::sim::RobotModel> model =
        nsr::sim::load_urdf(urdf_file().string(), world, meshes);
    if (!model) nsr::fuzz::finding("load_urdf returned no model");
    fetch_like = looks_like_a_fetch(*model);
  } catch (const std::runtime_error& error) {
    nsr::fuzz::expect_one_line_error(error);
    return 0;
  }
  if (!fetch_like) return 0;
  try {
    nsr::sim::FetchRobotOptions options;
    options.urdf_path = urdf_file().string();
    nsr::sim::FetchRobot robot(world, options);
  } catch (const std::runtime_error& error) {
    nsr::fuzz::expect_one_line_error(error);
  }
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Seeds: the project's URDFs
// ---------------------------------------------------------------------------------------------

std::vector<nsr::fuzz::GeneratedSeed> nsr::fuzz::generated_seeds() {
  std::vector<GeneratedSeed> seeds;
  seeds.push_back({"fetch.urdf", project_file("robots/fetch.urdf")});
  std::vector<std::filesystem::path> tests;
  for (const auto& entry : std::filesystem::directory_iterator(
           std::filesystem::path(NSR_SOURCE_DIR) / "tests" / "data" / "urdf"))
    if (entry.path().extension() == ".urdf") tests.push_back(entry.path());
  std::sort(tests.begin(), tests.end());
  for (const std::filesystem::path& test : tests)
    seeds.push_back({test.filename().string(), read_file(test)});
  return seeds;
}
