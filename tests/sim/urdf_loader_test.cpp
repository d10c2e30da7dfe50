// Tests of sim/urdf_loader: errors, structure (joints, frames, visuals), kinematics against
// hand-composed transforms, merged mass properties, armature, collision filtering and a
// pendulum's dynamics. Fixtures: tests/data/urdf/*.urdf and tests/data/meshes/*.obj.

#include "sim/urdf_loader.h"

#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <typeinfo>
#include <vector>

#include "sim/collision_filter.h"
#include "sim/mesh_library.h"
#include "sim/physics_world.h"
#include "sim/robot_model.h"

#ifndef NSR_TEST_DATA_DIR
#error "NSR_TEST_DATA_DIR must be defined by the build (tests/sim/CMakeLists.txt)"
#endif

namespace nsr::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

std::string urdf_fixture(const std::string& name) {
  return std::string(NSR_TEST_DATA_DIR) + "/urdf/" + name;
}
std::string mesh_fixture(const std::string& name) {
  return std::string(NSR_TEST_DATA_DIR) + "/meshes/" + name;
}

// URDF's fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// A URDF <origin xyz rpy>.
Eigen::Isometry3d origin(const Eigen::Vector3d& xyz, const Eigen::Vector3d& roll_pitch_yaw) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = rpy(roll_pitch_yaw(0), roll_pitch_yaw(1), roll_pitch_yaw(2));
  X.translation() = xyz;
  return X;
}

Eigen::Isometry3d rotation_about(const Eigen::Vector3d& axis, double angle) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  return X;
}

Eigen::Isometry3d translation_along(const Eigen::Vector3d& axis, double distance) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = distance * axis.normalized();
  return X;
}

// Both the rotation and translation of `actual` match `expected` to `tolerance`.
void expect_isometry_near(const Eigen::Isometry3d& actual, const Eigen::Isometry3d& expected,
                          double tolerance, const std::string& what) {
  const double rotation_error = (actual.linear() - expected.linear()).cwiseAbs().maxCoeff();
  const double translation_error = (actual.translation() - expected.translation()).norm();
  EXPECT_LE(rotation_error, tolerance) << what << ": rotation\n"
                                       << actual.linear() << "\nexpected\n"
                                       << expected.linear();
  EXPECT_LE(translation_error, tolerance)
      << what << ": translation " << actual.translation().transpose() << " expected "
      << expected.translation().transpose();
}

// Principal moments of a symmetric inertia tensor, ascending.
Eigen::Vector3d principal_moments(const Eigen::Matrix3d& inertia) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia).eigenvalues();
}

// A Bullet diagonal inertia, sorted ascending.
Eigen::Vector3d sorted(const btVector3& moments) {
  std::array<double, 3> m = {moments.x(), moments.y(), moments.z()};
  std::sort(m.begin(), m.end());
  return {m[0], m[1], m[2]};
}

// A symmetric tensor from URDF's six <inertia> values.
Eigen::Matrix3d inertia(double ixx, double ixy, double ixz, double iyy, double iyz, double izz) {
  Eigen::Matrix3d I;
  I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
  return I;
}

// One URDF <inertial>, expressed in some body frame L: mass, centre c_L, inertia about c in L.
struct Inertial {
  double mass;
  Eigen::Vector3d com_L;
  Eigen::Matrix3d inertia_about_com_L;
};

// An <inertial> of a link whose frame F sits at X_LF in the body frame L.
Inertial inertial_in_body(const Eigen::Isometry3d& X_LF, const Eigen::Isometry3d& X_FC, double mass,
                          const Eigen::Matrix3d& I_C) {
  const Eigen::Isometry3d X_LC = X_LF * X_FC;
  const Eigen::Matrix3d R = X_LC.linear();
  return {mass, X_LC.translation(), R * I_C * R.transpose()};
}

// Combined mass, centre of mass and inertia about the combined centre (parallel-axis theorem).
Inertial combine(const std::vector<Inertial>& parts) {
  Inertial total{0.0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()};
  for (const Inertial& p : parts) {
    total.mass += p.mass;
    total.com_L += p.mass * p.com_L;
  }
  total.com_L /= total.mass;
  for (const Inertial& p : parts) {
    const Eigen::Vector3d d = p.com_L - total.com_L;
    total.inertia_about_com_L +=
        p.inertia_about_com_L +
        p.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  return total;
}

// The inertia tensor Bullet uses for the body carrying `frame`, about its centre of mass, in the
// axes of that frame: R_FI diag(moments) R_FI^T, with R_FI from the frame's X_IF.
Eigen::Matrix3d bullet_inertia_in_frame(const RobotModel& model, int frame) {
  const FrameInfo& info = model.frames()[frame];
  const btVector3 moments = info.bullet_link < 0
                                ? model.multibody().getBaseInertia()
                                : model.multibody().getLinkInertia(info.bullet_link);
  const Eigen::Matrix3d R_FI = info.X_IF.linear().transpose();
  return R_FI * Eigen::Vector3d(moments.x(), moments.y(), moments.z()).asDiagonal() *
         R_FI.transpose();
}

// Loads `file` expecting a std::runtime_error; returns its message ("" if none was thrown).
std::string load_error(const std::string& file, const UrdfLoadOptions& options = {}) {
  PhysicsWorld world;
  MeshLibrary meshes;
  try {
    load_urdf(file, world, meshes, options);
  } catch (const std::runtime_error& error) {
    return error.what();
  } catch (const std::exception& error) {
    ADD_FAILURE() << file << ": threw a " << typeid(error).name()
                  << ", not std::runtime_error: " << error.what();
    return error.what();
  }
  ADD_FAILURE() << "loading " << file << " did not throw";
  return "";
}

// ---------------------------------------------------------------------------------------------
// The hand-written description of two_link_arm.urdf
// ---------------------------------------------------------------------------------------------

const Eigen::Isometry3d kShoulderOrigin = origin({0.1, 0.02, 0.2}, {0.1, 0.2, 0.3});
const Eigen::Vector3d kShoulderAxis = Eigen::Vector3d::UnitZ();
const Eigen::Isometry3d kElbowOrigin = origin({0.3, -0.01, 0.02}, {-0.2, 0.5, 0.4});
const Eigen::Vector3d kElbowAxis{0.6, 0.8, 0.0};
const Eigen::Isometry3d kWristOrigin = origin({0.2, 0.03, 0.05}, {0.3, -0.4, 1.0});
const Eigen::Isometry3d kSliderOrigin = origin({0.05, 0.02, -0.01}, {0.0, 0.3, 0.2});
const Eigen::Vector3d kSliderAxis = Eigen::Vector3d::UnitY();

struct ArmPoses {
  Eigen::Isometry3d base, upper_arm, forearm, hand, finger;
};

// Forward kinematics of the arm by composing the URDF origins and joint motions.
ArmPoses arm_poses(const Eigen::Isometry3d& X_WRoot, double shoulder, double elbow, double slider) {
  ArmPoses p;
  p.base = X_WRoot;
  p.upper_arm = p.base * kShoulderOrigin * rotation_about(kShoulderAxis, shoulder);
  p.forearm = p.upper_arm * kElbowOrigin * rotation_about(kElbowAxis, elbow);
  p.hand = p.forearm * kWristOrigin;
  p.finger = p.hand * kSliderOrigin * translation_along(kSliderAxis, slider);
  return p;
}

// The arm's inertials, each in its own link frame.
const Inertial kBaseInertial{5.0, {0.01, -0.02, 0.03}, inertia(0.05, 0, 0, 0.06, 0, 0.07)};
const Eigen::Isometry3d kUpperArmCom = origin({0.15, 0.01, -0.02}, {0.3, -0.2, 0.1});
const Eigen::Matrix3d kUpperArmI = inertia(0.02, 0.001, -0.002, 0.03, 0.0015, 0.025);
const Eigen::Isometry3d kForearmCom = origin({0.1, 0.02, 0.01}, {0.2, 0.1, -0.3});
const Eigen::Matrix3d kForearmI = inertia(0.004, -0.0005, 0.0003, 0.006, 0.0002, 0.005);
const Eigen::Isometry3d kHandCom = origin({0.03, -0.01, 0.02}, {-0.5, 0.2, 0.7});
const Eigen::Matrix3d kHandI = inertia(0.001, 0.0001, -0.0002, 0.0015, 0.00005, 0.0012);
const Eigen::Isometry3d kFingerCom = origin({0.01, 0.0, 0.02}, {0.0, 0.0, 0.0});
const Eigen::Matrix3d kFingerI = inertia(0.0001, 0, 0, 0.0002, 0, 0.00015);

// A non-trivial root pose: a rotation about an oblique axis and a translation.
Eigen::Isometry3d oblique_root_pose() {
  Eigen::Isometry3d X = rotation_about(Eigen::Vector3d(1.0, 2.0, 3.0), 0.7);
  X.translation() = Eigen::Vector3d(0.5, -0.3, 0.8);
  return X;
}

// The arm loaded into a fresh world.
struct LoadedArm {
  explicit LoadedArm(const UrdfLoadOptions& options = {},
                     const std::string& file = "two_link_arm.urdf")
      : model(load_urdf(urdf_fixture(file), world, meshes, options)) {}
  PhysicsWorld world;
  MeshLibrary meshes;
  std::unique_ptr<RobotModel> model;
};

// Sets the named joints, updates kinematics and checks every frame against arm_poses().
void expect_arm_kinematics(RobotModel& model, const Eigen::Isometry3d& X_WRoot, double shoulder,
                           double elbow, double slider, bool elbow_locked = false) {
  model.set_joint_position(model.joint_index("shoulder"), shoulder);
  if (!elbow_locked) model.set_joint_position(model.joint_index("elbow"), elbow);
  model.set_joint_position(model.joint_index("slider"), slider);
  model.update_kinematics();
  const ArmPoses expected = arm_poses(X_WRoot, shoulder, elbow, slider);
  const std::string q = " at q = (" + std::to_string(shoulder) + ", " + std::to_string(elbow) +
                        ", " + std::to_string(slider) + ")";
  expect_isometry_near(model.X_WF(model.frame_index("base_link")), expected.base, 1e-9,
                       "base_link" + q);
  expect_isometry_near(model.X_WF(model.frame_index("upper_arm")), expected.upper_arm, 1e-9,
                       "upper_arm" + q);
  expect_isometry_near(model.X_WF(model.frame_index("forearm")), expected.forearm, 1e-9,
                       "forearm" + q);
  expect_isometry_near(model.X_WF(model.frame_index("hand")), expected.hand, 1e-9, "hand" + q);
  expect_isometry_near(model.X_WF(model.frame_index("finger")), expected.finger, 1e-9,
                       "finger" + q);
}

const std::vector<std::array<double, 3>> kArmConfigurations = {
    {0.0, 0.0, 0.0},  {0.4, 0.0, 0.0},     {0.0, -1.1, 0.0},
    {0.0, 0.0, 0.03}, {-1.2, 2.5, -0.008}, {1.0, -3.0, 0.025}};

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

struct ErrorCase {
  std::string label;                   // test name suffix
  std::string file;                    // fixture under tests/data/urdf/
  std::vector<std::string> mentioned;  // what the message must name besides the file
};

void PrintTo(const ErrorCase& error_case, std::ostream* os) { *os << error_case.file; }

class UrdfLoaderErrorTest : public ::testing::TestWithParam<ErrorCase> {};

// Each broken URDF throws std::runtime_error whose one-line message names the URDF file and the
// offending element (link, joint or mesh file).
TEST_P(UrdfLoaderErrorTest, ThrowsOneLineErrorNamingFileAndElement) {
  const ErrorCase& c = GetParam();
  const std::string message = load_error(urdf_fixture(c.file));
  EXPECT_THAT(message, HasSubstr(c.file));
  for (const std::string& element : c.mentioned) EXPECT_THAT(message, HasSubstr(element));
  EXPECT_THAT(message, Not(HasSubstr("\n")));
  EXPECT_THAT(message, Not(HasSubstr("\r")));
}

INSTANTIATE_TEST_SUITE_P(
    BrokenUrdfs, UrdfLoaderErrorTest,
    ::testing::Values(
        ErrorCase{"MissingFile", "does_not_exist.urdf", {}},
        // XML errors carry no element name: the message must give the line where the parser
        // failed (TinyXML stops at line 10, the </robot> that does not close <link>).
        ErrorCase{"MalformedXml", "malformed_xml.urdf", {"line 10"}},
        ErrorCase{"UnknownJointTypeBall", "unknown_joint_type.urdf", {"wrist_ball", "ball"}},
        ErrorCase{"UnknownJointTypeScrew", "screw_joint_type.urdf", {"wrist_screw", "screw"}},
        ErrorCase{"MissingMesh", "missing_mesh.urdf", {"hand", "no_such_mesh.obj"}},
        ErrorCase{
            "MeshWithoutTriangles", "mesh_without_triangles.urdf", {"hand", "no_triangles.obj"}},
        ErrorCase{"GarbageMesh", "garbage_mesh.urdf", {"hand", "garbage.obj"}},
        ErrorCase{"ZeroMass", "zero_mass.urdf", {"light_link"}},
        ErrorCase{"NegativeMass", "negative_mass.urdf", {"antimatter_link"}},
        ErrorCase{"InertiaViolatesTriangleInequality", "bad_inertia.urdf", {"impossible_link"}},
        ErrorCase{"MovingLinkWithoutInertial", "no_inertial.urdf", {"ghost_link", "hinge"}},
        ErrorCase{"FloatingJoint", "floating_joint.urdf", {"free_flyer"}},
        // Found by fuzzing: urdfdom leaks the links of a loop (docs/reliability.md, "Fuzzing").
        ErrorCase{"JointsFormALoop", "joint_loop.urdf", {"joint 'elbow'", "forearm", "loop"}},
        ErrorCase{"JointIsItsOwnParent", "self_parent_joint.urdf", {"twist", "hand", "loop"}}),
    [](const ::testing::TestParamInfo<ErrorCase>& info) { return info.param.label; });

// Options naming things that are wrong are errors too: an excluded pair with an unknown link,
// armature on a prismatic joint, and a package folder where the mesh is not.
TEST(UrdfLoaderTest, BadOptionsThrowNamingTheElement) {
  UrdfLoadOptions unknown_pair;
  unknown_pair.excluded_collision_pairs = {{"upper_arm", "no_such_link"}};
  std::string message = load_error(urdf_fixture("two_link_arm.urdf"), unknown_pair);
  EXPECT_THAT(message, HasSubstr("two_link_arm.urdf"));
  EXPECT_THAT(message, HasSubstr("no_such_link"));

  UrdfLoadOptions prismatic_armature;
  prismatic_armature.joint_armature = {{"slide", 0.01}};
  message = load_error(urdf_fixture("armature.urdf"), prismatic_armature);
  EXPECT_THAT(message, HasSubstr("armature.urdf"));
  EXPECT_THAT(message, HasSubstr("carriage"));

  UrdfLoadOptions wrong_package;
  wrong_package.package_directories = {{"nsr_test_data", "/nonexistent/nsr_test_package"}};
  message = load_error(urdf_fixture("two_link_arm.urdf"), wrong_package);
  EXPECT_THAT(message, HasSubstr("two_link_arm.urdf"));
  EXPECT_THAT(message, HasSubstr("cube.obj"));
  EXPECT_THAT(message, HasSubstr("hand"));
}

// ---------------------------------------------------------------------------------------------
// Structure of the arm
// ---------------------------------------------------------------------------------------------

// Only moving joints become joints, with their types, limits, effort and damping copied;
// the fixed wrist is merged away.
TEST(UrdfLoaderTest, ArmJointsTypesLimitsAndDamping) {
  LoadedArm arm;
  const RobotModel& model = *arm.model;
  EXPECT_EQ(model.name(), "two_link_arm");
  ASSERT_EQ(model.joints().size(), 3u);
  EXPECT_THROW(model.joint_index("wrist_fixed"), std::out_of_range);

  const JointInfo& shoulder = model.joints()[model.joint_index("shoulder")];
  EXPECT_EQ(shoulder.type, JointType::kRevolute);
  EXPECT_TRUE(shoulder.has_limits);
  EXPECT_DOUBLE_EQ(shoulder.lower, -1.5);
  EXPECT_DOUBLE_EQ(shoulder.upper, 1.25);
  EXPECT_DOUBLE_EQ(shoulder.effort, 30.0);
  EXPECT_DOUBLE_EQ(shoulder.damping, 0.7);

  const JointInfo& elbow = model.joints()[model.joint_index("elbow")];
  EXPECT_EQ(elbow.type, JointType::kContinuous);
  EXPECT_FALSE(elbow.has_limits);
  EXPECT_DOUBLE_EQ(elbow.damping, 0.3);

  const JointInfo& slider = model.joints()[model.joint_index("slider")];
  EXPECT_EQ(slider.type, JointType::kPrismatic);
  EXPECT_TRUE(slider.has_limits);
  EXPECT_DOUBLE_EQ(slider.lower, -0.01);
  EXPECT_DOUBLE_EQ(slider.upper, 0.04);
  EXPECT_DOUBLE_EQ(slider.effort, 10.0);
  EXPECT_DOUBLE_EQ(slider.damping, 5.0);

  // Each joint moves its own Bullet link, and its velocity index is 6 + its dof.
  std::vector<int> links, velocity_indices;
  for (const JointInfo& joint : model.joints()) {
    links.push_back(joint.bullet_link);
    velocity_indices.push_back(joint.velocity_index);
    EXPECT_EQ(joint.velocity_index, 6 + model.multibody().getLink(joint.bullet_link).m_dofOffset);
  }
  std::sort(links.begin(), links.end());
  std::sort(velocity_indices.begin(), velocity_indices.end());
  EXPECT_EQ(links, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(velocity_indices, (std::vector<int>{6, 7, 8}));
  EXPECT_EQ(model.multibody().getNumLinks(), 3);
  EXPECT_EQ(model.multibody().getNumDofs(), 3);
  EXPECT_TRUE(model.multibody().hasFixedBase());
}

// Every URDF link is a frame, the fixed child included; it rides on its parent's Bullet link.
TEST(UrdfLoaderTest, ArmFramesForEveryLink) {
  LoadedArm arm;
  const RobotModel& model = *arm.model;
  ASSERT_EQ(model.frames().size(), 5u);
  for (const char* name : {"base_link", "upper_arm", "forearm", "hand", "finger"})
    EXPECT_TRUE(model.has_frame(name)) << name;
  EXPECT_FALSE(model.has_frame("wrist_fixed"));
  EXPECT_THROW(model.frame_index("no_such_link"), std::out_of_range);

  auto link_of = [&](const char* name) {
    return model.frames()[model.frame_index(name)].bullet_link;
  };
  EXPECT_EQ(link_of("base_link"), -1);
  EXPECT_EQ(link_of("upper_arm"), model.joints()[model.joint_index("shoulder")].bullet_link);
  EXPECT_EQ(link_of("forearm"), model.joints()[model.joint_index("elbow")].bullet_link);
  EXPECT_EQ(link_of("hand"), link_of("forearm"));
  EXPECT_EQ(link_of("finger"), model.joints()[model.joint_index("slider")].bullet_link);
  // Every body has a collider (the base's is static) and the fixed child shares its parent's.
  for (const char* name : {"base_link", "upper_arm", "forearm", "hand", "finger"})
    EXPECT_NE(model.collider_of_frame(model.frame_index(name)), nullptr) << name;
  EXPECT_EQ(model.collider_of_frame(model.frame_index("hand")),
            model.collider_of_frame(model.frame_index("forearm")));
}

// Visuals keep their frame, origin, geometry kind and size, mesh scale and colour; the relative
// and package:// mesh paths resolve to tests/data/meshes/cube.obj.
TEST(UrdfLoaderTest, ArmVisualsGeometryAndMeshPaths) {
  LoadedArm arm;
  const RobotModel& model = *arm.model;
  ASSERT_EQ(model.visuals().size(), 6u);
  auto visuals_of = [&](const char* frame) {
    std::vector<VisualInfo> out;
    for (const VisualInfo& v : model.visuals())
      if (model.frames().at(v.frame).name == frame) out.push_back(v);
    return out;
  };
  using Kind = GeometryInfo::Kind;

  const auto base = visuals_of("base_link");
  ASSERT_EQ(base.size(), 1u);
  EXPECT_EQ(base[0].geometry.kind, Kind::kBox);
  EXPECT_TRUE(base[0].geometry.box_size.isApprox(Eigen::Vector3d(0.2, 0.3, 0.1)));
  expect_isometry_near(base[0].X_FV, origin({0, 0, 0.05}, {0, 0, 0}), 1e-12, "base visual");
  // Colours: a named top-level material and an inline one (urdfdom parses them as float).
  EXPECT_TRUE(base[0].rgba.isApprox(Eigen::Vector4d(0.5, 0.5, 0.5, 1.0), 1e-6));

  const auto upper = visuals_of("upper_arm");
  ASSERT_EQ(upper.size(), 1u);
  EXPECT_EQ(upper[0].geometry.kind, Kind::kCylinder);
  EXPECT_DOUBLE_EQ(upper[0].geometry.radius, 0.03);
  EXPECT_DOUBLE_EQ(upper[0].geometry.length, 0.3);
  expect_isometry_near(upper[0].X_FV, origin({0.15, 0, 0}, {0, std::numbers::pi / 2, 0}), 1e-12,
                       "upper_arm visual");
  EXPECT_TRUE(upper[0].rgba.isApprox(Eigen::Vector4d(0.1, 0.2, 0.9, 1.0), 1e-6))
      << upper[0].rgba.transpose();

  const auto forearm = visuals_of("forearm");
  ASSERT_EQ(forearm.size(), 1u);
  EXPECT_EQ(forearm[0].geometry.kind, Kind::kSphere);
  EXPECT_DOUBLE_EQ(forearm[0].geometry.radius, 0.05);

  const auto hand = visuals_of("hand");
  ASSERT_EQ(hand.size(), 2u);
  const fs::path cube = mesh_fixture("cube.obj");
  for (const VisualInfo& v : hand) {
    EXPECT_EQ(v.geometry.kind, Kind::kMesh);
    ASSERT_TRUE(fs::exists(v.geometry.mesh_path)) << v.geometry.mesh_path;
    EXPECT_TRUE(fs::equivalent(v.geometry.mesh_path, cube)) << v.geometry.mesh_path;
    EXPECT_TRUE(fs::path(v.geometry.mesh_path).is_absolute()) << v.geometry.mesh_path;
  }
  EXPECT_TRUE(hand[0].geometry.mesh_scale.isApprox(Eigen::Vector3d(2, 2, 2)));  // relative path
  expect_isometry_near(hand[0].X_FV, origin({0.01, 0.02, 0.03}, {0.1, 0.2, 0.3}), 1e-12,
                       "hand visual");
  EXPECT_TRUE(hand[1].geometry.mesh_scale.isApprox(Eigen::Vector3d(1, 1, 1)));  // package://

  const auto finger = visuals_of("finger");
  ASSERT_EQ(finger.size(), 1u);
  EXPECT_EQ(finger[0].geometry.kind, Kind::kBox);
  EXPECT_TRUE(finger[0].geometry.box_size.isApprox(Eigen::Vector3d(0.02, 0.01, 0.04)));

  // The mesh was read once, through the shared library.
  EXPECT_EQ(arm.meshes.size(), 1);
}

// package_directories maps package://NAME/ to a folder (here the fixtures' folder itself).
TEST(UrdfLoaderTest, PackageDirectoryOption) {
  UrdfLoadOptions options;
  options.package_directories = {{"nsr_test_data", std::string(NSR_TEST_DATA_DIR)}};
  LoadedArm arm(options);
  int meshes = 0;
  for (const VisualInfo& v : arm.model->visuals())
    if (v.geometry.kind == GeometryInfo::Kind::kMesh) {
      ++meshes;
      EXPECT_TRUE(fs::equivalent(v.geometry.mesh_path, mesh_fixture("cube.obj")));
    }
  EXPECT_EQ(meshes, 2);
}

// The colliders sit where the URDF puts them, with the mesh scale applied to the hull: the
// forearm body's compound holds the forearm's sphere and the hand's scaled cube hull.
TEST(UrdfLoaderTest, ArmCollisionShapesPlacedAndScaled) {
  LoadedArm arm;
  const RobotModel& model = *arm.model;
  const int hand = model.frame_index("hand");
  const int forearm = model.frame_index("forearm");
  const btMultiBodyLinkCollider* collider = model.collider_of_frame(hand);
  ASSERT_NE(collider, nullptr);
  const auto* compound = dynamic_cast<const btCompoundShape*>(collider->getCollisionShape());
  ASSERT_NE(compound, nullptr);
  ASSERT_EQ(compound->getNumChildShapes(), 2);
  int hulls = 0, spheres = 0;
  for (int i = 0; i < compound->getNumChildShapes(); ++i) {
    const btCollisionShape* child = compound->getChildShape(i);
    const btTransform X_IG = compound->getChildTransform(i);
    if (const auto* hull = dynamic_cast<const btConvexHullShape*>(child)) {
      ++hulls;
      // Hull points in the hand frame: X_FI * X_IG * p.
      const Eigen::Isometry3d X_FI = model.frames()[hand].X_IF.inverse();
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
      EXPECT_EQ(hull->getNumPoints(), 8);
      for (int p = 0; p < hull->getNumPoints(); ++p) {
        const btVector3 q = X_IG * hull->getUnscaledPoints()[p];
        const Eigen::Vector3d p_F = X_FI * Eigen::Vector3d(q.x(), q.y(), q.z());
        lo = lo.cwiseMin(p_F);
        hi = hi.cwiseMax(p_F);
      }
      EXPECT_TRUE(lo.isApprox(Eigen::Vector3d(0.0, -0.025, -0.03), 1e-9)) << lo.transpose();
      EXPECT_TRUE(hi.isApprox(Eigen::Vector3d(0.04, 0.025, 0.03), 1e-9)) << hi.transpose();
    } else if (const auto* sphere = dynamic_cast<const btSphereShape*>(child)) {
      ++spheres;
      EXPECT_DOUBLE_EQ(sphere->getRadius(), 0.05 + 0.001);  // grown by the 1 mm margin
      const Eigen::Isometry3d X_FI = model.frames()[forearm].X_IF.inverse();
      const Eigen::Vector3d centre_F =
          X_FI * Eigen::Vector3d(X_IG.getOrigin().x(), X_IG.getOrigin().y(), X_IG.getOrigin().z());
      EXPECT_TRUE(centre_F.isApprox(Eigen::Vector3d(0.1, 0, 0), 1e-9)) << centre_F.transpose();
    }
  }
  EXPECT_EQ(hulls, 1);
  EXPECT_EQ(spheres, 1);
}

// ---------------------------------------------------------------------------------------------
// Kinematics
// ---------------------------------------------------------------------------------------------

// X_WF of every link equals the hand-composed URDF chain (revolute, oblique continuous, fixed,
// prismatic) at several joint positions, with the root at the origin.
TEST(UrdfLoaderTest, KinematicsMatchHandComposedTransforms) {
  LoadedArm arm;
  for (const auto& [shoulder, elbow, slider] : kArmConfigurations)
    expect_arm_kinematics(*arm.model, Eigen::Isometry3d::Identity(), shoulder, elbow, slider);
}

// The same with X_WRoot a rotation about an oblique axis plus a translation.
TEST(UrdfLoaderTest, KinematicsWithRootPose) {
  UrdfLoadOptions options;
  options.X_WRoot = oblique_root_pose();
  LoadedArm arm(options);
  for (const auto& [shoulder, elbow, slider] : kArmConfigurations)
    expect_arm_kinematics(*arm.model, options.X_WRoot, shoulder, elbow, slider);
}

// A joint origin override replaces the translation of that joint's origin (a moving and a fixed
// joint here), keeps its rotation, and moves every frame below it by the change, expressed in the
// parent frame; naming a joint the URDF does not have is a one-line error.
TEST(UrdfLoaderTest, JointOriginOverrideMovesTheChildFrames) {
  LoadedArm plain;
  UrdfLoadOptions options;
  const Eigen::Vector3d elbow_origin(0.3001, -0.0101, 0.0202);  // URDF (0.3, -0.01, 0.02)
  const Eigen::Vector3d wrist_origin(0.2, 0.03, 0.0504);        // URDF (0.2, 0.03, 0.05)
  options.joint_origin_overrides = {{"elbow", elbow_origin}, {"wrist_fixed", wrist_origin}};
  LoadedArm moved(options);
  for (RobotModel* model : {plain.model.get(), moved.model.get()}) {
    model->set_joint_position(model->joint_index("shoulder"), 0.4);
    model->set_joint_position(model->joint_index("elbow"), -0.7);
    model->update_kinematics();
  }
  const auto X = [](const LoadedArm& arm, const char* frame) {
    return arm.model->X_WF(arm.model->frame_index(frame));
  };
  // The upper arm is above both joints: unchanged.
  expect_isometry_near(X(moved, "upper_arm"), X(plain, "upper_arm"), 1e-12, "upper_arm");
  // The forearm: its origin moves by the change in the upper arm's frame, rotation unchanged.
  const Eigen::Isometry3d X_WU = X(plain, "upper_arm");
  const Eigen::Vector3d elbow_change = elbow_origin - Eigen::Vector3d(0.3, -0.01, 0.02);
  EXPECT_LE((X(moved, "forearm").translation() - X(plain, "forearm").translation() -
             X_WU.linear() * elbow_change)
                .norm(),
            1e-12);
  EXPECT_LE((X(moved, "forearm").linear() - X(plain, "forearm").linear()).cwiseAbs().maxCoeff(),
            1e-12);
  // The hand, below both: the forearm's shift plus the wrist's change in the forearm's frame.
  const Eigen::Vector3d wrist_change = wrist_origin - Eigen::Vector3d(0.2, 0.03, 0.05);
  EXPECT_LE((X(moved, "hand").translation() - X(plain, "hand").translation() -
             X_WU.linear() * elbow_change - X(plain, "forearm").linear() * wrist_change)
                .norm(),
            1e-12);

  UrdfLoadOptions unknown;
  unknown.joint_origin_overrides = {{"knee", Eigen::Vector3d::Zero()}};
  const std::string message = load_error(urdf_fixture("two_link_arm.urdf"), unknown);
  EXPECT_THAT(message, HasSubstr("two_link_arm.urdf"));
  EXPECT_THAT(message, HasSubstr("knee"));
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

// A prismatic joint translates its child along its axis (in the joint frame) by q, and moves
// nothing else: finger - finger(0) = q * R_W(joint) axis.
TEST(UrdfLoaderTest, PrismaticJointTranslatesAlongAxis) {
  UrdfLoadOptions options;
  options.X_WRoot = oblique_root_pose();
  LoadedArm arm(options);
  RobotModel& model = *arm.model;
  const int finger = model.frame_index("finger");
  const int hand = model.frame_index("hand");
  const int slider = model.joint_index("slider");
  model.update_kinematics();
  const Eigen::Isometry3d finger0 = model.X_WF(finger);
  const Eigen::Isometry3d hand0 = model.X_WF(hand);
  model.set_joint_position(slider, 0.03);
  model.update_kinematics();
  EXPECT_NEAR(model.joint_position(slider), 0.03, 1e-15);
  const Eigen::Isometry3d finger1 = model.X_WF(finger);
  const Eigen::Vector3d axis_W = finger0.linear() * kSliderAxis;
  EXPECT_LE((finger1.translation() - finger0.translation() - 0.03 * axis_W).norm(), 1e-9);
  EXPECT_LE((finger1.linear() - finger0.linear()).cwiseAbs().maxCoeff(), 1e-9);
  expect_isometry_near(model.X_WF(hand), hand0, 1e-12, "hand does not move");
}

// MuJoCo's mobile base: three slide joints along the root frame's axes, unlimited and damped,
// carry the root link; moving one translates every frame and changes nothing else.
TEST(UrdfLoaderTest, BaseSlideJointsCarryTheRoot) {
  UrdfLoadOptions options;
  options.X_WRoot = oblique_root_pose();
  options.base_slide_joints = true;
  options.base_slide_damping = 1e3;
  LoadedArm arm(options);
  RobotModel& model = *arm.model;
  const int axes[3] = {model.joint_index("base_slide_x"), model.joint_index("base_slide_y"),
                       model.joint_index("base_slide_z")};
  for (int joint : axes) {
    EXPECT_EQ(model.joints()[joint].type, JointType::kPrismatic);
    EXPECT_FALSE(model.joints()[joint].has_limits);
    EXPECT_EQ(model.joints()[joint].damping, 1e3);
  }
  model.update_kinematics();
  const int hand = model.frame_index("hand");
  const int root = model.frame_index(model.frames().front().name);
  expect_isometry_near(model.X_WF(root), options.X_WRoot, 1e-12, "root at X_WRoot");
  const Eigen::Isometry3d hand0 = model.X_WF(hand);
  model.set_joint_position(axes[1], 0.1);
  model.set_joint_position(axes[2], -0.02);
  model.update_kinematics();
  const Eigen::Vector3d shift_W = options.X_WRoot.linear() * Eigen::Vector3d(0, 0.1, -0.02);
  EXPECT_LE((model.X_WF(hand).translation() - hand0.translation() - shift_W).norm(), 1e-9);
  EXPECT_LE((model.X_WF(hand).linear() - hand0.linear()).cwiseAbs().maxCoeff(), 1e-12);
}

// A joint override replaces the URDF's limits and damping; overriding an unlimited joint is an
// error naming it.
TEST(UrdfLoaderTest, JointOverrideReplacesLimitsAndDamping) {
  UrdfLoadOptions options;
  options.joint_overrides["slider"] = {0.01, 0.03, 9.0};
  LoadedArm arm(options);
  const JointInfo& slider = arm.model->joints()[arm.model->joint_index("slider")];
  EXPECT_EQ(slider.lower, 0.01);
  EXPECT_EQ(slider.upper, 0.03);
  EXPECT_EQ(slider.damping, 9.0);

  UrdfLoadOptions unlimited;
  unlimited.joint_overrides["elbow"] = {0.0, 1.0, 1.0};
  const std::string message = load_error(urdf_fixture("two_link_arm.urdf"), unlimited);
  EXPECT_THAT(message, HasSubstr("two_link_arm.urdf"));
  EXPECT_THAT(message, HasSubstr("elbow"));
}

// Bullet's link frames are the bodies' inertial frames: each sits at its body's (merged)
// centre of mass, so the frames' X_IF carry the inertial offsets exactly.
TEST(UrdfLoaderTest, BulletLinkFramesSitAtCentresOfMass) {
  UrdfLoadOptions options;
  options.X_WRoot = oblique_root_pose();
  LoadedArm arm(options);
  RobotModel& model = *arm.model;
  const double q[3] = {0.3, -0.7, 0.01};
  model.set_joint_position(model.joint_index("shoulder"), q[0]);
  model.set_joint_position(model.joint_index("elbow"), q[1]);
  model.set_joint_position(model.joint_index("slider"), q[2]);
  model.update_kinematics();
  const ArmPoses poses = arm_poses(options.X_WRoot, q[0], q[1], q[2]);
  auto com_W = [&](const char* frame) {
    const int link = model.frames()[model.frame_index(frame)].bullet_link;
    const btVector3 c = link < 0
                            ? model.multibody().getBaseWorldTransform().getOrigin()
                            : model.multibody().getLink(link).m_cachedWorldTransform.getOrigin();
    return Eigen::Vector3d(c.x(), c.y(), c.z());
  };
  const Inertial forearm_body =
      combine({inertial_in_body(Eigen::Isometry3d::Identity(), kForearmCom, 1.0, kForearmI),
               inertial_in_body(kWristOrigin, kHandCom, 0.5, kHandI)});
  EXPECT_LE((com_W("base_link") - poses.base * kBaseInertial.com_L).norm(), 1e-9);
  EXPECT_LE((com_W("upper_arm") - poses.upper_arm * kUpperArmCom.translation()).norm(), 1e-9);
  EXPECT_LE((com_W("forearm") - poses.forearm * forearm_body.com_L).norm(), 1e-9);
  EXPECT_LE((com_W("finger") - poses.finger * kFingerCom.translation()).norm(), 1e-9);
}

// A locked revolute joint becomes fixed at its angle: it leaves joints(), its child rides on the
// parent's body, sits at the rotated pose, and the body's mass includes the child's.
TEST(UrdfLoaderTest, LockedJointBecomesFixedAtAngle) {
  UrdfLoadOptions options;
  options.X_WRoot = oblique_root_pose();
  options.locked_joints = {{"elbow", 0.7}};
  LoadedArm arm(options);
  RobotModel& model = *arm.model;
  ASSERT_EQ(model.joints().size(), 2u);
  EXPECT_THROW(model.joint_index("elbow"), std::out_of_range);
  EXPECT_EQ(model.frames().size(), 5u);
  EXPECT_EQ(model.multibody().getNumLinks(), 2);
  const int upper_link = model.frames()[model.frame_index("upper_arm")].bullet_link;
  EXPECT_EQ(model.frames()[model.frame_index("forearm")].bullet_link, upper_link);
  EXPECT_EQ(model.frames()[model.frame_index("hand")].bullet_link, upper_link);
  EXPECT_NEAR(model.multibody().getLinkMass(upper_link), 2.0 + 1.0 + 0.5, 1e-12);
  for (const auto& [shoulder, elbow, slider] : kArmConfigurations) {
    (void)elbow;
    expect_arm_kinematics(model, options.X_WRoot, shoulder, 0.7, slider, /*elbow_locked=*/true);
  }
}

// A locked prismatic joint becomes fixed at its displacement along the axis.
TEST(UrdfLoaderTest, LockedPrismaticJointBecomesFixedAtDisplacement) {
  UrdfLoadOptions options;
  options.locked_joints = {{"slider", 0.02}};
  LoadedArm arm(options);
  RobotModel& model = *arm.model;
  ASSERT_EQ(model.joints().size(), 2u);
  EXPECT_THROW(model.joint_index("slider"), std::out_of_range);
  EXPECT_EQ(model.frames()[model.frame_index("finger")].bullet_link,
            model.frames()[model.frame_index("hand")].bullet_link);
  model.set_joint_position(model.joint_index("shoulder"), -0.4);
  model.set_joint_position(model.joint_index("elbow"), 1.3);
  model.update_kinematics();
  const ArmPoses expected = arm_poses(Eigen::Isometry3d::Identity(), -0.4, 1.3, 0.02);
  expect_isometry_near(model.X_WF(model.frame_index("finger")), expected.finger, 1e-9, "finger");
  expect_isometry_near(model.X_WF(model.frame_index("hand")), expected.hand, 1e-9, "hand");
}

// ---------------------------------------------------------------------------------------------
// Mass properties
// ---------------------------------------------------------------------------------------------

// A body made of a link and its fixed child has the summed mass and, about the combined centre
// of mass, the parallel-axis combination of both inertias: same principal moments, and the
// same full tensor in the link's axes. Single-link bodies keep their URDF tensor (diagonalised).
TEST(UrdfLoaderTest, MergedMassProperties) {
  LoadedArm arm;
  const RobotModel& model = *arm.model;
  const btMultiBody& multibody = model.multibody();

  // forearm + hand (fixed wrist), in the forearm frame.
  const Inertial expected =
      combine({inertial_in_body(Eigen::Isometry3d::Identity(), kForearmCom, 1.0, kForearmI),
               inertial_in_body(kWristOrigin, kHandCom, 0.5, kHandI)});
  const int forearm = model.frame_index("forearm");
  const int link = model.frames()[forearm].bullet_link;
  EXPECT_NEAR(multibody.getLinkMass(link), 1.5, 1e-12);
  const Eigen::Vector3d moments = sorted(multibody.getLinkInertia(link));
  const Eigen::Vector3d expected_moments = principal_moments(expected.inertia_about_com_L);
  EXPECT_LE((moments - expected_moments).cwiseAbs().maxCoeff(), 1e-9)
      << moments.transpose() << " expected " << expected_moments.transpose();
  EXPECT_LE((bullet_inertia_in_frame(model, forearm) - expected.inertia_about_com_L)
                .cwiseAbs()
                .maxCoeff(),
            1e-9);
  // The centre of mass in the forearm frame is the inverse of X_IF's translation.
  EXPECT_LE((model.frames()[forearm].X_IF.inverse().translation() - expected.com_L).norm(), 1e-9);

  // upper_arm alone: the rotated, non-diagonal URDF tensor.
  const Inertial upper =
      inertial_in_body(Eigen::Isometry3d::Identity(), kUpperArmCom, 2.0, kUpperArmI);
  const int upper_frame = model.frame_index("upper_arm");
  EXPECT_NEAR(multibody.getLinkMass(model.frames()[upper_frame].bullet_link), 2.0, 1e-12);
  EXPECT_LE((sorted(multibody.getLinkInertia(model.frames()[upper_frame].bullet_link)) -
             principal_moments(kUpperArmI))
                .cwiseAbs()
                .maxCoeff(),
            1e-9);
  EXPECT_LE((bullet_inertia_in_frame(model, upper_frame) - upper.inertia_about_com_L)
                .cwiseAbs()
                .maxCoeff(),
            1e-9);

  // The fixed base keeps its mass and inertia.
  EXPECT_NEAR(multibody.getBaseMass(), 5.0, 1e-12);
  EXPECT_LE(
      (sorted(multibody.getBaseInertia()) - principal_moments(kBaseInertial.inertia_about_com_L))
          .cwiseAbs()
          .maxCoeff(),
      1e-9);
}

// Locking the elbow merges three links (upper_arm, forearm at 0.7 rad, hand) into one body
// whose principal moments are the parallel-axis combination of all three.
TEST(UrdfLoaderTest, MergedMassPropertiesThroughLockedJoint) {
  UrdfLoadOptions options;
  options.locked_joints = {{"elbow", 0.7}};
  LoadedArm arm(options);
  const RobotModel& model = *arm.model;
  const Eigen::Isometry3d X_UF = kElbowOrigin * rotation_about(kElbowAxis, 0.7);  // forearm in U
  const Inertial expected =
      combine({inertial_in_body(Eigen::Isometry3d::Identity(), kUpperArmCom, 2.0, kUpperArmI),
               inertial_in_body(X_UF, kForearmCom, 1.0, kForearmI),
               inertial_in_body(X_UF * kWristOrigin, kHandCom, 0.5, kHandI)});
  const int upper = model.frame_index("upper_arm");
  const int link = model.frames()[upper].bullet_link;
  EXPECT_NEAR(model.multibody().getLinkMass(link), 3.5, 1e-12);
  EXPECT_LE((sorted(model.multibody().getLinkInertia(link)) -
             principal_moments(expected.inertia_about_com_L))
                .cwiseAbs()
                .maxCoeff(),
            1e-9);
  EXPECT_LE(
      (bullet_inertia_in_frame(model, upper) - expected.inertia_about_com_L).cwiseAbs().maxCoeff(),
      1e-9);
}

// An inertial override replaces the URDF's <inertial>: mass, centre of mass and moments are the
// override's; a non-positive override mass is an error naming the link.
TEST(UrdfLoaderTest, InertialOverrideReplacesUrdfInertial) {
  PhysicsWorld world;
  MeshLibrary meshes;
  UrdfLoadOptions options;
  InertialOverride heavy;
  heavy.mass_kg = 4.0;
  heavy.p_LC = Eigen::Vector3d(0.0, 0.0, 0.2);
  heavy.I_C = Eigen::Vector3d(0.1, 0.2, 0.3).asDiagonal();
  options.inertial_overrides = {{"rotor", heavy}};
  const auto model = load_urdf(urdf_fixture("armature.urdf"), world, meshes, options);
  const int link = model->joints()[model->joint_index("spin")].bullet_link;
  EXPECT_DOUBLE_EQ(model->multibody().getLinkMass(link), 4.0);
  EXPECT_LE((sorted(model->multibody().getLinkInertia(link)) - Eigen::Vector3d(0.1, 0.2, 0.3))
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
  // Bullet's link frame is the centre of mass: 0.2 m up the rotor frame.
  const int rotor = model->frame_index("rotor");
  EXPECT_LE((model->frames()[rotor].X_IF.translation() - Eigen::Vector3d(0, 0, -0.2)).norm(),
            1e-12);

  UrdfLoadOptions massless;
  massless.inertial_overrides = {{"rotor", InertialOverride{}}};
  const std::string message = load_error(urdf_fixture("armature.urdf"), massless);
  EXPECT_THAT(message, HasSubstr("armature.urdf"));
  EXPECT_THAT(message, HasSubstr("rotor"));
}

// Armature adds exactly its value to the moment about a revolute joint's axis (here z, a
// principal axis), and nothing to the other moments or to the mass.
TEST(UrdfLoaderTest, ArmatureAddsToMomentAboutJointAxis) {
  PhysicsWorld world;
  MeshLibrary meshes;
  UrdfLoadOptions plain;
  UrdfLoadOptions with_armature;
  with_armature.joint_armature = {{"spin", 0.004}};
  const auto a = load_urdf(urdf_fixture("armature.urdf"), world, meshes, plain);
  const auto b = load_urdf(urdf_fixture("armature.urdf"), world, meshes, with_armature);
  const int link_a = a->joints()[a->joint_index("spin")].bullet_link;
  const int link_b = b->joints()[b->joint_index("spin")].bullet_link;
  EXPECT_LE((sorted(a->multibody().getLinkInertia(link_a)) - Eigen::Vector3d(0.011, 0.023, 0.031))
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
  EXPECT_LE((sorted(b->multibody().getLinkInertia(link_b)) - Eigen::Vector3d(0.011, 0.023, 0.035))
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
  EXPECT_DOUBLE_EQ(b->multibody().getLinkMass(link_b), 1.5);
  // In the link's axes the tensor gains exactly armature * z z^T.
  const int rotor_a = a->frame_index("rotor");
  const int rotor_b = b->frame_index("rotor");
  const Eigen::Matrix3d delta =
      bullet_inertia_in_frame(*b, rotor_b) - bullet_inertia_in_frame(*a, rotor_a);
  Eigen::Matrix3d expected_delta = Eigen::Matrix3d::Zero();
  expected_delta(2, 2) = 0.004;
  EXPECT_LE((delta - expected_delta).cwiseAbs().maxCoeff(), 1e-12) << delta;
  // The other joint is untouched.
  EXPECT_EQ(
      sorted(a->multibody().getLinkInertia(a->joints()[a->joint_index("slide")].bullet_link)),
      sorted(b->multibody().getLinkInertia(b->joints()[b->joint_index("slide")].bullet_link)));
}

// Armature about an oblique axis (the arm's elbow, axis 0.6 x + 0.8 y of a body with a full
// tensor) adds armature to a^T I a and leaves the inertia about perpendicular axes unchanged.
TEST(UrdfLoaderTest, ArmatureAboutObliqueAxis) {
  UrdfLoadOptions with_armature;
  with_armature.joint_armature = {{"elbow", 0.02}};
  LoadedArm plain;
  LoadedArm armed(with_armature);
  const int forearm = plain.model->frame_index("forearm");
  const Eigen::Matrix3d delta = bullet_inertia_in_frame(*armed.model, forearm) -
                                bullet_inertia_in_frame(*plain.model, forearm);
  const Eigen::Vector3d a = kElbowAxis.normalized();
  EXPECT_LE((delta - 0.02 * a * a.transpose()).cwiseAbs().maxCoeff(), 1e-9) << delta;
}

// ---------------------------------------------------------------------------------------------
// Collision filtering
// ---------------------------------------------------------------------------------------------

WorldSettings zero_gravity() {
  WorldSettings settings;
  settings.gravity_W.setZero();
  return settings;
}

// Parent and child colliders overlap at q = 0 (base-link1 and link1-link2) but never collide:
// no contacts, and the joints stay at 0. A free box pushed into link2 does make contacts, so
// the colliders are live. (Today this holds through the disableParentCollision flag the loader
// passes to Bullet's setupRevolute/setupPrismatic; the filter's parent-child entries come too late
// for pairs that overlap from the start, see ExcludedCollisionPairSilencesSiblings.)
TEST(UrdfLoaderTest, ParentAndChildNeverCollide) {
  PhysicsWorld world(zero_gravity());
  MeshLibrary meshes;
  auto model = load_urdf(urdf_fixture("overlapping_parent_child.urdf"), world, meshes);
  ASSERT_EQ(model->joints().size(), 2u);
  for (int i = 0; i < 20; ++i) {
    world.step();
    EXPECT_EQ(world.contact_point_count(), 0) << "substep " << i;
  }
  EXPECT_NEAR(model->joint_position(model->joint_index("j1")), 0.0, 1e-12);
  EXPECT_NEAR(model->joint_position(model->joint_index("j2")), 0.0, 1e-12);

  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() = Eigen::Vector3d(0.0, 0.05, 0.42);  // 3 cm into link2's top face
  world.add_free_box(X_WB, Eigen::Vector3d::Constant(0.05), 1.0);
  world.step();
  EXPECT_GT(world.contact_point_count(), 0);
}

// Two sibling links whose boxes overlap at q = 0 collide by default (the control for the next
// tests): contacts appear and push the hinges apart.
TEST(UrdfLoaderTest, OverlappingSiblingsCollideByDefault) {
  PhysicsWorld world(zero_gravity());
  MeshLibrary meshes;
  auto model = load_urdf(urdf_fixture("overlapping_siblings.urdf"), world, meshes);
  world.step();
  EXPECT_GT(world.contact_point_count(), 0);
}

// Naming the siblings in excluded_collision_pairs stops their contacts: none in 20 substeps,
// and the hinges stay at 0. (Fails while the exclusion is registered only after the colliders
// entered the broadphase: the filter is asked when a pair is created, and this pair was created
// when the colliders were added, so it keeps colliding until the boxes separate.)
TEST(UrdfLoaderTest, ExcludedCollisionPairSilencesSiblings) {
  PhysicsWorld world(zero_gravity());
  MeshLibrary meshes;
  UrdfLoadOptions options;
  options.excluded_collision_pairs = {{"right_link", "left_link"}};
  auto model = load_urdf(urdf_fixture("overlapping_siblings.urdf"), world, meshes, options);
  int contacts = 0;
  for (int i = 0; i < 20; ++i) {
    world.step();
    contacts += world.contact_point_count();
  }
  EXPECT_EQ(contacts, 0) << "contact points summed over 20 substeps";
  EXPECT_NEAR(model->joint_position(model->joint_index("left_hinge")), 0.0, 1e-12);
  EXPECT_NEAR(model->joint_position(model->joint_index("right_hinge")), 0.0, 1e-12);
}

// With self_collision = false the siblings do not collide either.
TEST(UrdfLoaderTest, SelfCollisionOffSilencesSiblings) {
  PhysicsWorld world(zero_gravity());
  MeshLibrary meshes;
  UrdfLoadOptions options;
  options.self_collision = false;
  auto model = load_urdf(urdf_fixture("overlapping_siblings.urdf"), world, meshes, options);
  world.step(5);
  EXPECT_EQ(world.contact_point_count(), 0);
  EXPECT_NEAR(model->joint_position(model->joint_index("left_hinge")), 0.0, 1e-12);
}

// A robot's exclusions die with it: once the robot is destroyed, the world's filter no longer
// excludes its colliders' pairs. The filter keys exclusions by collider address, and the
// allocator hands later colliders the freed addresses, so a stale entry would silently stop a
// new robot's (or a new body's) contacts. Checked on the filter itself (behaviour depends on
// address reuse, which is not deterministic).
TEST(UrdfLoaderTest, ExclusionsDoNotOutliveTheirRobot) {
  PhysicsWorld world(zero_gravity());
  MeshLibrary meshes;
  const auto* filter = dynamic_cast<const CollisionFilter*>(
      world.bullet_world().getPairCache()->getOverlapFilterCallback());
  ASSERT_NE(filter, nullptr);
  UrdfLoadOptions options;
  options.excluded_collision_pairs = {{"left_link", "right_link"}};
  auto model = load_urdf(urdf_fixture("overlapping_siblings.urdf"), world, meshes, options);
  const btCollisionObject* left = model->collider_of_frame(model->frame_index("left_link"));
  const btCollisionObject* right = model->collider_of_frame(model->frame_index("right_link"));
  ASSERT_TRUE(filter->is_excluded(left, right));  // the option took effect in the filter
  model.reset();
  EXPECT_EQ(world.bullet_world().getNumMultibodies(), 0);
  EXPECT_EQ(world.bullet_world().getNumCollisionObjects(), 0);
  // Only the addresses are compared; nothing is dereferenced.
  EXPECT_FALSE(filter->is_excluded(left, right))
      << "the destroyed robot's exclusion is still in the world's collision filter";
}

// ---------------------------------------------------------------------------------------------
// Ownership
// ---------------------------------------------------------------------------------------------

// Two robots can share a world; destroying one removes its multibody and colliders.
TEST(UrdfLoaderTest, ModelsAddAndRemoveThemselves) {
  PhysicsWorld world;
  MeshLibrary meshes;
  auto first = load_urdf(urdf_fixture("two_link_arm.urdf"), world, meshes);
  const int objects_one = world.bullet_world().getNumCollisionObjects();
  EXPECT_EQ(objects_one, 4);  // base, upper_arm, forearm+hand, finger
  auto second = load_urdf(urdf_fixture("two_link_arm.urdf"), world, meshes);
  EXPECT_EQ(world.bullet_world().getNumMultibodies(), 2);
  EXPECT_EQ(world.bullet_world().getNumCollisionObjects(), 2 * objects_one);
  EXPECT_EQ(meshes.size(), 1);
  world.step(3);
  second.reset();
  EXPECT_EQ(world.bullet_world().getNumMultibodies(), 1);
  EXPECT_EQ(world.bullet_world().getNumCollisionObjects(), objects_one);
  first.reset();
  EXPECT_EQ(world.bullet_world().getNumMultibodies(), 0);
  EXPECT_EQ(world.bullet_world().getNumCollisionObjects(), 0);
}

// ---------------------------------------------------------------------------------------------
// Dynamics
// ---------------------------------------------------------------------------------------------

// Angle of the pendulum after `substeps` from rest at horizontal, with an optional armature.
double pendulum_angle(int substeps, double armature = 0.0) {
  PhysicsWorld world;  // gravity -9.81 z, 0.002 s substeps
  MeshLibrary meshes;
  UrdfLoadOptions options;
  if (armature > 0) options.joint_armature = {{"swing", armature}};
  auto model = load_urdf(urdf_fixture("pendulum.urdf"), world, meshes, options);
  world.step(substeps);
  EXPECT_EQ(world.contact_point_count(), 0);
  return model->joint_position(model->joint_index("swing"));
}

// Released from horizontal, the pendulum starts with alpha = m g l / (I_cm + m l^2) from the
// URDF (2 kg, l = 0.3 m, I_cm = 0.42 kg m^2: alpha = 9.81 rad/s^2), so after t = 0.2 s its angle
// is 0.5 alpha t^2 within 2% (the sphere collider's own inertia would give alpha ~ 32).
TEST(UrdfLoaderTest, PendulumFallsWithUrdfInertia) {
  const double m = 2.0, l = 0.3, I_cm = 0.42, g = 9.81;
  const int substeps = 100;
  const double t = substeps * WorldSettings{}.timestep_s;
  const double alpha = m * g * l / (I_cm + m * l * l);
  const double expected = 0.5 * alpha * t * t;
  const double theta = pendulum_angle(substeps);
  EXPECT_NEAR(theta, expected, 0.02 * expected) << "alpha " << alpha;
}

// With armature on the joint, alpha = m g l / (I_cm + m l^2 + armature).
TEST(UrdfLoaderTest, PendulumFallsSlowerWithArmature) {
  const double m = 2.0, l = 0.3, I_cm = 0.42, g = 9.81, armature = 0.3;
  const int substeps = 100;
  const double t = substeps * WorldSettings{}.timestep_s;
  const double alpha = m * g * l / (I_cm + m * l * l + armature);
  const double expected = 0.5 * alpha * t * t;
  const double theta = pendulum_angle(substeps, armature);
  EXPECT_NEAR(theta, expected, 0.02 * expected) << "alpha " << alpha;
}

}  // namespace
}  // namespace nsr::sim
