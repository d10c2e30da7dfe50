// Tests of sim/mesh_library: reading triangle meshes with assimp, caching them by path, and
// the errors for missing, empty and unreadable files.

#include "sim/mesh_library.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <stdexcept>
#include <string>

#ifndef NSR_TEST_DATA_DIR
#error "NSR_TEST_DATA_DIR must be defined by the build (tests/sim/CMakeLists.txt)"
#endif
#ifndef NSR_PROJECT_DIR
#error "NSR_PROJECT_DIR must be defined by the build (tests/sim/CMakeLists.txt)"
#endif

namespace nsr::sim {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::string mesh_fixture(const std::string& name) {
  return std::string(NSR_TEST_DATA_DIR) + "/meshes/" + name;
}

// Loads `path` expecting a std::runtime_error; returns its message ("" if none was thrown).
std::string load_error(MeshLibrary& library, const std::string& path) {
  try {
    library.load(path);
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  ADD_FAILURE() << "loading " << path << " did not throw std::runtime_error";
  return "";
}

// The unit cube's 6 quads become 12 triangles, and joining identical vertices leaves its 8
// corners; the bounding box is [-0.5, 0.5]^3 and every index is in range.
TEST(MeshLibraryTest, LoadsUnitCube) {
  MeshLibrary library;
  const auto mesh = library.load(mesh_fixture("cube.obj"));
  ASSERT_NE(mesh, nullptr);
  EXPECT_EQ(mesh->path, mesh_fixture("cube.obj"));
  EXPECT_EQ(mesh->vertices.size(), 8u);
  EXPECT_EQ(mesh->triangles.size(), 12u);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_DOUBLE_EQ(mesh->bounding_box_min(axis), -0.5) << "axis " << axis;
    EXPECT_DOUBLE_EQ(mesh->bounding_box_max(axis), 0.5) << "axis " << axis;
  }
  for (const auto& triangle : mesh->triangles)
    for (int index : triangle) {
      EXPECT_GE(index, 0);
      EXPECT_LT(index, static_cast<int>(mesh->vertices.size()));
    }
}

// The cube's triangles are wound counter-clockwise seen from outside: each normal points away
// from the centre, and the signed volume (divergence theorem) is +1 m^3.
TEST(MeshLibraryTest, CubeTrianglesAreCounterClockwiseOutward) {
  MeshLibrary library;
  const auto mesh = library.load(mesh_fixture("cube.obj"));
  double volume = 0.0;
  for (const auto& t : mesh->triangles) {
    const Eigen::Vector3d& a = mesh->vertices[t[0]];
    const Eigen::Vector3d& b = mesh->vertices[t[1]];
    const Eigen::Vector3d& c = mesh->vertices[t[2]];
    const Eigen::Vector3d normal = (b - a).cross(c - a);
    EXPECT_GT(normal.dot((a + b + c) / 3.0), 0.0);
    volume += a.dot(b.cross(c)) / 6.0;
  }
  EXPECT_NEAR(volume, 1.0, 1e-12);
}

// A mesh is read once: the second load of the same path returns the same shared object, and
// the library holds one mesh.
TEST(MeshLibraryTest, CachesByPath) {
  MeshLibrary library;
  EXPECT_EQ(library.size(), 0);
  const auto first = library.load(mesh_fixture("cube.obj"));
  const auto second = library.load(mesh_fixture("cube.obj"));
  EXPECT_EQ(first.get(), second.get());
  EXPECT_EQ(library.size(), 1);
}

// A missing file is a std::runtime_error naming the path, on one line, and nothing is cached.
TEST(MeshLibraryTest, MissingFileNamesPath) {
  MeshLibrary library;
  const std::string path = mesh_fixture("no_such_mesh.obj");
  const std::string message = load_error(library, path);
  EXPECT_THAT(message, HasSubstr(path));
  EXPECT_THAT(message, Not(HasSubstr("\n")));
  EXPECT_EQ(library.size(), 0);
}

// A file with vertices but no faces has no triangles: an error naming the path, not cached.
TEST(MeshLibraryTest, MeshWithoutTrianglesNamesPath) {
  MeshLibrary library;
  const std::string path = mesh_fixture("no_triangles.obj");
  const std::string message = load_error(library, path);
  EXPECT_THAT(message, HasSubstr(path));
  EXPECT_THAT(message, Not(HasSubstr("\n")));
  EXPECT_EQ(library.size(), 0);
}

// A file of garbage is an error naming the path (whether assimp rejects it or reads nothing).
TEST(MeshLibraryTest, GarbageFileNamesPath) {
  MeshLibrary library;
  const std::string path = mesh_fixture("garbage.obj");
  const std::string message = load_error(library, path);
  EXPECT_THAT(message, HasSubstr(path));
  EXPECT_THAT(message, Not(HasSubstr("\n")));
  EXPECT_EQ(library.size(), 0);
}

// A failed load leaves the library usable: a good mesh loads after a bad one.
TEST(MeshLibraryTest, LoadsAfterAnError) {
  MeshLibrary library;
  load_error(library, mesh_fixture("no_triangles.obj"));
  EXPECT_EQ(library.load(mesh_fixture("cube.obj"))->triangles.size(), 12u);
  EXPECT_EQ(library.size(), 1);
}

// One of the project's own meshes (Fetch's gripper_link collision hull) loads with the bounds
// written in its file.
TEST(MeshLibraryTest, LoadsProjectGripperMesh) {
  MeshLibrary library;
  const auto mesh =
      library.load(std::string(NSR_PROJECT_DIR) + "/meshes/fetch/collision/gripper_link.ply");
  EXPECT_GT(mesh->triangles.size(), 0u);
  EXPECT_NEAR(mesh->bounding_box_min.x(), -0.1540, 1e-4);
  EXPECT_NEAR(mesh->bounding_box_max.x(), -0.0320, 1e-4);
  EXPECT_NEAR(mesh->bounding_box_min.y(), -0.063, 1e-4);
  EXPECT_NEAR(mesh->bounding_box_max.y(), 0.063, 1e-4);
  EXPECT_NEAR(mesh->bounding_box_min.z(), -0.0399, 1e-4);
  EXPECT_NEAR(mesh->bounding_box_max.z(), 0.0396, 1e-4);
}

}  // namespace
}  // namespace nsr::sim
