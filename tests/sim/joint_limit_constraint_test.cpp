// JointLimitConstraint (sim/joint_limit_constraint): the robot's own hard-limit rows are Bullet's
// btMultiBodyJointLimitConstraint rows, bit for bit, where Bullet's M^-1 is used (outside a solve
// with MuJoCo's joint inertia), without body B's zero side.

#include "sim/joint_limit_constraint.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <gtest/gtest.h>

#include <memory>

#include "sim/fetch_env.h"

namespace nsr::sim {
namespace {

// The rows each constraint makes of the robot's present state.
struct Rows {
  btMultiBodyConstraintArray rows;
  btMultiBodyJacobianData data;
};

void make_rows(btMultiBodyConstraint& constraint, btMultiBody& body,
               const btContactSolverInfo& info, Rows& out) {
  body.setCompanionId(-1);
  constraint.createConstraintRows(out.rows, out.data, info);
  body.setCompanionId(-1);
}

TEST(JointLimitConstraint, RowsAreBulletsBitForBit) {
  std::unique_ptr<FetchEnv> env = make_fetch_env("FetchPickAndPlace");
  env->step(Eigen::Vector4d(0.3, -0.2, 0.1, 0.5));  // moving, away from the start
  RobotModel& model = env->robot().model();
  btMultiBody& body = model.multibody();
  const JointInfo& finger = model.joints()[model.joint_index("r_gripper_finger_joint")];
  const int ndof = 6 + body.getNumDofs();
  btContactSolverInfo info;
  info.m_timeStep = 0.002;
  info.m_erp = 0.2;
  info.m_splitImpulse = false;
  // Bullet's articulated-body caches at this configuration (both fills read them).
  btAlignedObjectArray<btScalar> scratch_r;
  btAlignedObjectArray<btVector3> scratch_v;
  btAlignedObjectArray<btMatrix3x3> scratch_m;
  body.computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, scratch_r, scratch_v, scratch_m,
                                                            false, false, false);

  JointLimitConstraint ours(model, finger.bullet_link, finger.velocity_index, finger.lower,
                            finger.upper);
  btMultiBodyJointLimitConstraint bullets(&body, finger.bullet_link, finger.lower, finger.upper);
  // Past the lower limit, at it, inside (no row), past the upper one; closing and opening.
  int compared = 0;
  for (const double q : {finger.lower - 0.003, finger.lower, 0.5 * (finger.lower + finger.upper),
                         finger.upper + 0.002}) {
    for (const double qdot : {-0.4, 0.25}) {
      body.setJointPos(finger.bullet_link, q);
      body.setJointVel(finger.bullet_link, qdot);
      Rows a, b;
      make_rows(ours, body, info, a);
      make_rows(bullets, body, info, b);
      ASSERT_EQ(a.rows.size(), b.rows.size()) << "q " << q;
      for (int r = 0; r < a.rows.size(); ++r) {
        const btMultiBodySolverConstraint& x = a.rows[r];
        const btMultiBodySolverConstraint& y = b.rows[r];
        SCOPED_TRACE(testing::Message() << "q " << q << ", qdot " << qdot << ", row " << r);
        EXPECT_EQ(x.m_orgDofIndex, y.m_orgDofIndex);
        EXPECT_EQ(x.m_jacDiagABInv, y.m_jacDiagABInv);
        EXPECT_EQ(x.m_rhs, y.m_rhs);
        EXPECT_EQ(x.m_rhsPenetration, y.m_rhsPenetration);
        EXPECT_EQ(x.m_cfm, y.m_cfm);
        EXPECT_EQ(x.m_lowerLimit, y.m_lowerLimit);
        EXPECT_EQ(x.m_upperLimit, y.m_upperLimit);
        // Ours acts on body A only; Bullet's puts the upper limit's -1 on body B (the same
        // robot) and a zero Jacobian on the other side. Their sums are the same.
        EXPECT_EQ(x.m_multiBodyB, nullptr);
        for (int i = 0; i < ndof; ++i) {
          const auto both = [&](const btAlignedObjectArray<btScalar>& v, int a_index, int b_index) {
            return v[a_index + i] + v[b_index + i];
          };
          EXPECT_EQ(a.data.m_jacobians[x.m_jacAindex + i],
                    both(b.data.m_jacobians, y.m_jacAindex, y.m_jacBindex));
          EXPECT_EQ(a.data.m_deltaVelocitiesUnitImpulse[x.m_jacAindex + i],
                    both(b.data.m_deltaVelocitiesUnitImpulse, y.m_jacAindex, y.m_jacBindex));
        }
        ++compared;
      }
    }
  }
  // Rows at and past each limit (2 velocities x (past lower, at lower, past upper)).
  EXPECT_EQ(compared, 6);
}

}  // namespace
}  // namespace nsr::sim
