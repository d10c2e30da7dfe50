// MuJoCo's exact armature and implicit damping (sim/mujoco_joint_inertia): the composite-rigid-
// body M, the factors and the Jacobians against Bullet's and the dense algebra, and the
// experiment's setup against MuJoCo's.

#include "sim/mujoco_joint_inertia.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <vector>

#include "sim/fetch_env.h"

namespace nsr::sim {
namespace {

// Bullet's M^-1 (6 + dofs square; the fixed base's rows and columns are zero) at the present
// configuration (a forward-dynamics pass of zero length first: the articulated inertias of the
// last substep are those of the configuration before its position update).
Eigen::MatrixXd bullet_inverse_mass(btMultiBody& body) {
  const int size = 6 + body.getNumDofs();
  Eigen::MatrixXd result(size, size);
  std::vector<btScalar> force(size, 0.0), response(size);
  btAlignedObjectArray<btScalar> scratch_r;
  btAlignedObjectArray<btVector3> scratch_v;
  btAlignedObjectArray<btMatrix3x3> scratch_m;
  body.computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, scratch_r, scratch_v, scratch_m,
                                                            false, false, false);
  for (int j = 0; j < size; ++j) {
    force[j] = 1.0;
    body.calcAccelerationDeltasMultiDof(force.data(), response.data(), scratch_r, scratch_v);
    force[j] = 0.0;
    for (int i = 0; i < size; ++i) result(i, j) = response[i];
  }
  return result;
}

// The seven arm joints of `model`, each with `armature` and `damping`.
std::vector<MujocoJointInertia::Joint> arm_joints(const RobotModel& model, double armature,
                                                  double damping) {
  std::vector<MujocoJointInertia::Joint> joints;
  for (const char* name : kFetchArmJointNames)
    joints.push_back({model.joints()[model.joint_index(name)].velocity_index, armature, damping});
  return joints;
}

TEST(MujocoJointInertia, CorrectionIsTheInverseOfMassPlusDiagonalArmature) {
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchPickAndPlace");
  env->step(Eigen::Vector4d(0.3, -0.2, 0.1, 0.5));  // a configuration that is not the start
  RobotModel& model = env->robot().model();
  btMultiBody& body = model.multibody();
  const int size = 6 + body.getNumDofs();

  std::vector<MujocoJointInertia::Joint> joints = arm_joints(model, 1.0, 50.0);
  joints[4].armature = 2.7538;  // forearm_roll
  MujocoJointInertia inertia(body, joints, 0.002);
  const btScalar* v = body.getVelocityVector();
  const std::vector<double> v_now(v, v + size);
  inertia.begin_solve(v_now);  // v - v_start = 0: the velocities stay as they are
  for (int i = 0; i < size; ++i) EXPECT_EQ(body.getVelocityVector()[i], v_now[i]);

  // Dense: M over the moving dofs, plus the armature on the diagonal.
  const Eigen::MatrixXd inverse_mass = bullet_inverse_mass(body);
  const int dofs = body.getNumDofs();
  Eigen::MatrixXd M = inverse_mass.bottomRightCorner(dofs, dofs).inverse();
  for (const MujocoJointInertia::Joint& joint : joints)
    M(joint.velocity_index - 6, joint.velocity_index - 6) += joint.armature;
  const Eigen::MatrixXd expected = M.inverse();

  // The composite-rigid-body M is Bullet's (the inverse of its articulated-body M^-1).
  const Eigen::MatrixXd bullet_mass = inverse_mass.bottomRightCorner(dofs, dofs).inverse();
  EXPECT_LT((inertia.mass_matrix() - bullet_mass).cwiseAbs().maxCoeff(),
            1e-9 * bullet_mass.cwiseAbs().maxCoeff());
  // (M + A)^-1 J^T for every unit row J (a column of (M + A)^-1); the base's entries 0.
  for (int j = 6; j < size; ++j) {
    std::vector<btScalar> jacobian(size, 0.0), delta(size, 1.0);
    jacobian[j] = 1.0;
    inertia.solve(jacobian.data(), delta.data());
    for (int i = 0; i < 6; ++i) EXPECT_EQ(delta[i], 0.0);
    for (int i = 6; i < size; ++i)
      EXPECT_NEAR(delta[i], expected(i - 6, j - 6), 1e-9 * expected.cwiseAbs().maxCoeff())
          << "entry " << i << ", " << j;
  }
  // J (M + A)^-1 J^T of a row along two joints at once.
  std::vector<btScalar> jacobian(size, 0.0), delta(size);
  jacobian[joints[1].velocity_index] = 1.0;
  jacobian[joints[3].velocity_index] = -0.5;
  const int a = joints[1].velocity_index - 6, b = joints[3].velocity_index - 6;
  const double want =
      expected(a, a) - 0.5 * (expected(a, b) + expected(b, a)) + 0.25 * expected(b, b);
  inertia.solve(jacobian.data(), delta.data());
  double inverse_mass_of_row = 0.0;
  for (int i = 0; i < size; ++i) inverse_mass_of_row += jacobian[i] * delta[i];
  EXPECT_NEAR(inverse_mass_of_row, want, 1e-9 * want);
}

TEST(MujocoJointInertia, FreeForceIsBulletsArticulatedBodyPass) {
  // tau - c(q, v) of the recursive Newton-Euler pass equals M qdd of Bullet's articulated-body
  // pass (gravity and a push as link forces, the joint torques, the velocity terms) at a moving
  // state.
  for (const char* task : {"FetchPickAndPlace", "FetchReach"}) {
    SCOPED_TRACE(task);
    std::unique_ptr<FetchEnv> env = make_fetch_env(task);
    for (int i = 0; i < 3; ++i) env->step(Eigen::Vector4d(0.9, -0.6, 0.4, -0.8));
    RobotModel& model = env->robot().model();
    btMultiBody& body = model.multibody();
    const int size = 6 + body.getNumDofs();
    const int dofs = body.getNumDofs();
    // Fast joint velocities (the velocity terms count) and a torque on every joint.
    std::vector<btScalar> velocities(body.getVelocityVector(), body.getVelocityVector() + size);
    for (int k = 0; k < dofs; ++k) velocities[6 + k] += 0.7 * std::sin(1.3 * k + 0.4);
    for (int k = 0; k < size; ++k)
      const_cast<btScalar*>(body.getVelocityVector())[k] = velocities[k];
    body.clearForcesAndTorques();
    for (int link = 0; link < body.getNumLinks(); ++link)
      if (body.getLink(link).m_dofCount == 1) body.addJointTorque(link, 3.0 * std::cos(0.7 * link));

    // Gravity as each link's force (as Bullet's applyGravity adds it), and a push on one link.
    for (int link = 0; link < body.getNumLinks(); ++link)
      body.addLinkForce(link, btVector3(0, 0, -9.81) * body.getLinkMass(link));
    body.addLinkForce(body.getNumLinks() - 1, btVector3(4.0, -2.0, 1.0));
    body.addLinkTorque(body.getNumLinks() - 1, btVector3(0.3, 0.2, -0.5));

    MujocoJointInertia inertia(body, arm_joints(model, 1.0, 50.0), 0.002);
    inertia.begin_solve(velocities);  // M at this configuration; the velocities unchanged
    Eigen::VectorXd ours(dofs);
    inertia.free_force(ours);

    // Bullet: one pass of 10 ms, then M (v1 - v0) / dt.
    btAlignedObjectArray<btScalar> scratch_r;
    btAlignedObjectArray<btVector3> scratch_v;
    btAlignedObjectArray<btMatrix3x3> scratch_m;
    const double dt = 0.01;
    body.computeAccelerationsArticulatedBodyAlgorithmMultiDof(dt, scratch_r, scratch_v, scratch_m,
                                                              false, false, false);
    Eigen::VectorXd acceleration(dofs);
    for (int k = 0; k < dofs; ++k)
      acceleration[k] = (body.getVelocityVector()[6 + k] - velocities[6 + k]) / dt;
    const Eigen::VectorXd bullet = inertia.mass_matrix() * acceleration;
    EXPECT_GT(bullet.cwiseAbs().maxCoeff(), 1.0);  // the comparison has something to compare
    for (int k = 0; k < dofs; ++k)
      EXPECT_NEAR(ours[k], bullet[k], 1e-10 * (1.0 + bullet.cwiseAbs().maxCoeff())) << "dof " << k;
  }
}

TEST(MujocoJointInertia, PointJacobianIsBullets) {
  // A row's Jacobian from the substep's kinematics equals Bullet's fillConstraintJacobianMultiDof
  // on every link (the fixed base's six entries, which move nothing, are 0 here).
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchPickAndPlace");
  env->step(Eigen::Vector4d(0.3, -0.2, 0.1, 0.5));
  RobotModel& model = env->robot().model();
  btMultiBody& body = model.multibody();
  const int size = 6 + body.getNumDofs();
  MujocoJointInertia inertia(body, arm_joints(model, 1.0, 50.0), 0.002);
  const btScalar* v = body.getVelocityVector();
  inertia.begin_solve(std::vector<double>(v, v + size));
  btAlignedObjectArray<btScalar> scratch_r;
  btAlignedObjectArray<btVector3> scratch_v;
  btAlignedObjectArray<btMatrix3x3> scratch_m;
  const btVector3 p_WC(1.2, 0.8, 0.45), linear(0.6, -0.48, 0.64), angular(0.1, 0.7, -0.2);
  for (int link = -1; link < body.getNumLinks(); ++link) {
    std::vector<btScalar> bullet(size), ours(size, 7.0);
    body.fillConstraintJacobianMultiDof(link, p_WC, angular, linear, bullet.data(), scratch_r,
                                        scratch_v, scratch_m);
    inertia.point_jacobian(link, p_WC, angular, linear, ours.data());
    for (int i = 0; i < 6; ++i) EXPECT_EQ(ours[i], 0.0);
    for (int i = 6; i < size; ++i) EXPECT_NEAR(ours[i], bullet[i], 1e-12) << link << ", " << i;
  }
}

TEST(MujocoJointInertia, AZeroArmatureJointIsOnlyDamped) {
  // MuJoCo's base slides: no armature, so (M + A)^-1 is M^-1 (the rows are not corrected).
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchReach");
  env->step(Eigen::Vector4d(0.3, -0.2, 0.1, 0.0));
  RobotModel& model = env->robot().model();
  btMultiBody& body = model.multibody();
  const int size = 6 + body.getNumDofs();
  const int joint = model.joints()[model.joint_index("elbow_flex_joint")].velocity_index;
  MujocoJointInertia inertia(body, {{joint, 0.0, 50.0}}, 0.002);
  const btScalar* v = body.getVelocityVector();
  const std::vector<double> v_now(v, v + size);
  inertia.begin_solve(v_now);
  const Eigen::MatrixXd inverse_mass = bullet_inverse_mass(body);
  for (int j = 6; j < size; ++j) {
    std::vector<btScalar> jacobian(size, 0.0), delta(size);
    jacobian[j] = 1.0;
    inertia.solve(jacobian.data(), delta.data());
    for (int i = 6; i < size; ++i)
      EXPECT_NEAR(delta[i], inverse_mass(i, j), 1e-9 * inverse_mass.cwiseAbs().maxCoeff())
          << i << ", " << j;
  }
  inertia.end_solve(v_now);  // dv = 0: nothing to damp
  for (int i = 0; i < size; ++i) EXPECT_NEAR(body.getVelocityVector()[i], v_now[i], 1e-15);
}

TEST(MujocoJointInertia, RejectsBadJoints) {
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchReach");
  btMultiBody& body = env->robot().model().multibody();
  EXPECT_THROW(MujocoJointInertia(body, {{3, 1.0, 0.0}}, 0.002), std::invalid_argument);
  EXPECT_THROW(MujocoJointInertia(body, {{7, -1.0, 0.0}}, 0.002), std::invalid_argument);
  EXPECT_THROW(MujocoJointInertia(body, {{7, 1.0, -1.0}}, 0.002), std::invalid_argument);
  EXPECT_THROW(MujocoJointInertia(body, {{6 + body.getNumDofs(), 1.0, 0.0}}, 0.002),
               std::invalid_argument);
}

TEST(MujocoJointInertia, ExactJointsGiveMujocosSetups) {
  // initial_gripper_xpos of MuJoCo 2.2.2 (measured on the Gymnasium-Robotics Fetch scenes). With
  // the armature as link inertia and the rotation-vector weld the Push and Slide setups end 5.0
  // and 6.1 mm from it. The exact model, measured: Push 0.24, Slide 0.30, Reach and PickAndPlace
  // 0.10 mm (with sequential impulses instead of the Newton solve 0.47 and 0.63 mm). Without the
  // base's slides (a fixed base) Push and Slide ended 3.1 and 2.9 mm off: MuJoCo's solver finds
  // the weld's forces with the base free as far as its floor contacts let it, which also MuJoCo
  // with a fixed base does not (MuJoCo 2.2.2 with the slides' armature set to 1e12: Push
  // 1.351298, here with a fixed base 1.351275); with Bullet's 2 base-floor contacts instead of
  // MuJoCo's 3 plane-mesh ones, 0.62 and 1.07 mm.
  const std::vector<std::pair<std::string, Eigen::Vector3d>> cases = {
      {"FetchPush", {1.348206, 0.748949, 0.413618}},
      {"FetchSlide", {0.996120, 0.748906, 0.412666}},
      {"FetchReach", {1.341855, 0.749101, 0.534707}},
      {"FetchPickAndPlace", {1.341955, 0.749100, 0.534707}}};
  for (const auto& [task, reference] : cases) {
    FetchTaskConfig config = FetchTaskConfig::from_id(task);
    config.exact_mujoco_joints = true;
    FetchEnv env(config);
    const double error = (env.initial_gripper_position() - reference).norm();
    std::cout << task << " exact setup: " << 1000 * error << " mm from MuJoCo's\n";
    EXPECT_LT(error, task == "FetchPush" || task == "FetchSlide" ? 0.0004 : 0.00015) << task;
  }
}

TEST(MujocoJointInertia, ExactTorsoRisesFromBelowItsLimitAsMujocos) {
  // The MJCF starts the torso at qpos0 = 0, 3.86 cm below its lower limit; the soft limit lifts
  // it against its damping of 1e7 through every episode. MuJoCo 2.2.2 (the Gymnasium-Robotics
  // FetchReach scene, zero actions): 1.250 mm after the setup, 1.382 / 2.556 / 7.365 mm after
  // 1 / 10 / 50 steps.
  FetchTaskConfig config = FetchTaskConfig::from_id("FetchReach");
  config.exact_mujoco_joints = true;
  FetchEnv env(config);
  env.reset(std::uint64_t{0});
  const RobotModel& model = env.robot().model();
  const int torso = model.joint_index("torso_lift_joint");
  EXPECT_NEAR(model.joint_position(torso), 0.001250, 0.00005);
  const std::map<int, double> mujoco = {{1, 0.001382}, {10, 0.002556}, {50, 0.007365}};
  for (int step = 1; step <= 50; ++step) {
    env.step(Eigen::Vector4d::Zero());
    if (mujoco.count(step)) {
      EXPECT_NEAR(model.joint_position(torso), mujoco.at(step), 0.0001) << "step " << step;
    }
  }
  // The base's slides (damping 1e11) hold it within a micrometre.
  for (const char* slide : {"base_slide_x", "base_slide_y", "base_slide_z"})
    EXPECT_LT(std::abs(model.joint_position(model.joint_index(slide))), 1e-6) << slide;
}

TEST(MujocoJointInertia, ExactJointsSaturateAtMujocosReachUnderFullPlusX) {
  // A MuJoCo 2.2.2 trace of 30 actions (1, 0, 0, 0) on the Gymnasium-Robotics Reach scene from the
  // env's start: the arm straightens (elbow_flex 0) and the grip stops at x 1.547276 after 20
  // steps, 1.548183 after 30, gripper_link's quaternion (0.7427, 0, 0.6696, 0). The approximation
  // reaches 1.55-1.57: its orientation rows lack MuJoCo 2.2.2's translational regulariser.
  FetchTaskConfig config = FetchTaskConfig::from_id("FetchReach");
  config.exact_mujoco_joints = true;
  FetchEnv env(config);
  for (int step = 1; step <= 30; ++step) {
    env.step(Eigen::Vector4d(1, 0, 0, 0));
    if (step == 20) {
      EXPECT_NEAR(env.robot().p_WGrip().x(), 1.547276, 0.0005);
    }
  }
  EXPECT_NEAR(env.robot().p_WGrip().x(), 1.548183, 0.0005);
  const Eigen::Quaterniond q(env.robot().X_WGripper().linear());
  EXPECT_NEAR(std::abs(q.w()), 0.7427, 0.002);
  EXPECT_NEAR(std::abs(q.y()), 0.6696, 0.002);
}

TEST(MujocoJointInertia, EndSolveIsMujocosImplicitDamping) {
  // The substep's velocity change through (M + A + h D)^-1 (M + A), for the arm and the fingers
  // with their MJCF armature and damping, against the dense algebra.
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchPickAndPlace");
  env->step(Eigen::Vector4d(0.3, -0.2, 0.1, 0.5));
  RobotModel& model = env->robot().model();
  btMultiBody& body = model.multibody();
  const int size = 6 + body.getNumDofs();
  std::vector<MujocoJointInertia::Joint> joints = arm_joints(model, 1.0, 50.0);
  for (const char* finger : {"r_gripper_finger_joint", "l_gripper_finger_joint"})
    joints.push_back({model.joints()[model.joint_index(finger)].velocity_index, 100.0, 1000.0});
  const double h = 0.002;
  MujocoJointInertia inertia(body, joints, h);
  const btScalar* v = body.getVelocityVector();
  std::vector<double> v_start(v, v + size);
  inertia.begin_solve(v_start);
  // A velocity change dv (as the solver's would be): pretend the start was v - dv.
  Eigen::VectorXd dv = Eigen::VectorXd::Zero(size);
  for (int i = 6; i < size; ++i) dv[i] = 0.01 * (i % 5) - 0.02;
  for (int i = 0; i < size; ++i) v_start[i] = v[i] - dv[i];
  std::vector<double> before(v, v + size);
  inertia.end_solve(v_start);
  // Dense: (M + A + h D)^-1 (M + A) dv over the moving dofs.
  const Eigen::MatrixXd inverse_mass = bullet_inverse_mass(body);
  const int dofs = body.getNumDofs();
  Eigen::MatrixXd MA = inverse_mass.bottomRightCorner(dofs, dofs).inverse();
  Eigen::MatrixXd MAD = MA;
  for (const MujocoJointInertia::Joint& joint : joints) {
    MA(joint.velocity_index - 6, joint.velocity_index - 6) += joint.armature;
    MAD(joint.velocity_index - 6, joint.velocity_index - 6) += joint.armature + h * joint.damping;
  }
  const Eigen::VectorXd want = MAD.ldlt().solve(MA * dv.tail(dofs));
  for (int i = 6; i < size; ++i) {
    const double got = dv[i] + (body.getVelocityVector()[i] - before[i]);
    EXPECT_NEAR(got, want[i - 6], 1e-9) << "dof " << i;
  }
}

}  // namespace
}  // namespace nsr::sim
