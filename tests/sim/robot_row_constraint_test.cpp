// RobotRowConstraint::fill_robot_row against Bullet's fillMultiBodyConstraint: outside a solve
// with MuJoCo's joint inertia the rows are Bullet's, bit for bit (the default model's steps stay
// what they were), without body B's zero side.

#include "sim/robot_row_constraint.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <vector>

#include "sim/fetch_env.h"

namespace nsr::sim {
namespace {

// A one-row constraint that fills its row both ways.
class OneRow : public RobotRowConstraint {
 public:
  explicit OneRow(RobotModel& robot, int link)
      : RobotRowConstraint(robot, link, 1, MULTIBODY_CONSTRAINT_LIMIT) {
    finalizeMultiDof();
  }
  void finalizeMultiDof() override {
    allocateJacobiansMultiDof();
    m_numDofsFinalized = m_jacSizeBoth;
  }
  void createConstraintRows(btMultiBodyConstraintArray&, btMultiBodyJacobianData&,
                            const btContactSolverInfo&) override {}
  double ours(btMultiBodySolverConstraint& row, btMultiBodyJacobianData& data,
              const btScalar* jacobian) {
    begin_rows();
    return fill_robot_row(row, data, jacobian, -1.0, 2.0);
  }
  double bullets(btMultiBodySolverConstraint& row, btMultiBodyJacobianData& data,
                 const btScalar* jacobian, const btContactSolverInfo& info) {
    const btVector3 zero(0, 0, 0);
    return fillMultiBodyConstraint(row, data, const_cast<btScalar*>(jacobian), jacobianB(0), zero,
                                   zero, zero, zero, 0.0, info, -1.0, 2.0);
  }
};

TEST(RobotRowConstraint, RowsAreBulletsBitForBit) {
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchPickAndPlace");
  env->step(Eigen::Vector4d(0.3, -0.2, 0.1, 0.5));  // moving, away from the start
  RobotModel& model = env->robot().model();
  btMultiBody& body = model.multibody();
  const int ndof = 6 + body.getNumDofs();
  const int gripper = model.frames()[model.frame_index("gripper_link")].bullet_link;
  OneRow constraint(model, gripper);
  btContactSolverInfo info;
  info.m_timeStep = 0.002;

  // A weld-like row at the gripper, and a joint row.
  btAlignedObjectArray<btScalar> scratch_r;
  btAlignedObjectArray<btVector3> scratch_v;
  btAlignedObjectArray<btMatrix3x3> scratch_m;
  std::vector<btScalar> point_row(ndof), joint_row(ndof, 0.0);
  body.fillConstraintJacobianMultiDof(gripper, btVector3(1.3, 0.7, 0.5), btVector3(0.2, 0, 0),
                                      btVector3(0.6, -0.8, 0), point_row.data(), scratch_r,
                                      scratch_v, scratch_m);
  joint_row[model.joints()[model.joint_index("elbow_flex_joint")].velocity_index] = 1.0;
  // And dense rows over every dof (sums of many products: where fused multiply-adds would
  // round differently from Bullet's build).
  std::vector<std::vector<btScalar>> rows = {point_row, joint_row};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int r = 0; r < 20; ++r) {
    std::vector<btScalar> dense(ndof, 0.0);
    for (int i = 6; i < ndof; ++i) dense[i] = uniform(rng);
    rows.push_back(dense);
  }

  for (const std::vector<btScalar>& jacobian : rows) {
    btMultiBodyJacobianData ours_data, bullet_data;
    btMultiBodySolverConstraint ours_row, bullet_row;
    body.setCompanionId(-1);
    const double ours_velocity = constraint.ours(ours_row, ours_data, jacobian.data());
    body.setCompanionId(-1);
    const double bullet_velocity =
        constraint.bullets(bullet_row, bullet_data, jacobian.data(), info);
    body.setCompanionId(-1);
    EXPECT_EQ(ours_velocity, bullet_velocity);
    EXPECT_EQ(ours_row.m_jacDiagABInv, bullet_row.m_jacDiagABInv);
    EXPECT_EQ(ours_row.m_rhs, bullet_row.m_rhs);
    EXPECT_EQ(ours_row.m_lowerLimit, bullet_row.m_lowerLimit);
    EXPECT_EQ(ours_row.m_upperLimit, bullet_row.m_upperLimit);
    EXPECT_EQ(ours_row.m_multiBodyA, bullet_row.m_multiBodyA);
    EXPECT_EQ(ours_row.m_multiBodyB, nullptr);  // Bullet's: the robot, with a zero Jacobian
    for (int i = 0; i < ndof; ++i) {
      EXPECT_EQ(ours_data.m_jacobians[ours_row.m_jacAindex + i],
                bullet_data.m_jacobians[bullet_row.m_jacAindex + i]);
      EXPECT_EQ(ours_data.m_deltaVelocitiesUnitImpulse[ours_row.m_jacAindex + i],
                bullet_data.m_deltaVelocitiesUnitImpulse[bullet_row.m_jacAindex + i])
          << i;
      EXPECT_EQ(bullet_data.m_jacobians[bullet_row.m_jacBindex + i], 0.0);
    }
    EXPECT_FALSE(constraint.rows_corrected());  // no solve with a joint inertia under way
  }
}

}  // namespace
}  // namespace nsr::sim
