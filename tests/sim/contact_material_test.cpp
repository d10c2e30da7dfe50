// MuJoCo's geom parameters, their mixing into a contact's and the pyramid's regulariser, against
// the contact dump of the Push scene after setup (measured with MuJoCo 2.2.2 on the
// Gymnasium-Robotics Fetch scenes).

#include "sim/contact_material.h"

#include <gtest/gtest.h>

#include <cmath>

namespace nsr::sim {
namespace {

TEST(ContactMaterial, RobotAgainstTableMixesAsMujoco) {
  // robot vs table/floor: solref (0.015, 1), solimp (0.945, 0.97, 0.0055), margin 0.001.
  const ContactPairParameters pair =
      mix_contact_materials(mujoco_robot_geom_material(), ContactMaterial{});
  EXPECT_DOUBLE_EQ(pair.soft.time_constant_s, 0.015);
  EXPECT_DOUBLE_EQ(pair.soft.damping_ratio, 1.0);
  EXPECT_DOUBLE_EQ(pair.soft.impedance_min, 0.945);
  EXPECT_DOUBLE_EQ(pair.soft.impedance_max, 0.97);
  EXPECT_DOUBLE_EQ(pair.soft.impedance_width, 0.0055);
  EXPECT_DOUBLE_EQ(pair.margin_m, 0.001);
  EXPECT_EQ(pair.condim, 3);
}

TEST(ContactMaterial, FingerAgainstTableIsCondimFourWithTorsion) {
  // finger vs table: condim 4 and friction (1, 0.05, 0.01), in either order.
  for (bool finger_first : {true, false}) {
    const ContactMaterial finger = mujoco_finger_geom_material();
    const ContactMaterial table;
    const ContactPairParameters pair =
        finger_first ? mix_contact_materials(finger, table) : mix_contact_materials(table, finger);
    EXPECT_EQ(pair.condim, 4);
    EXPECT_DOUBLE_EQ(pair.friction[0], 1.0);
    EXPECT_DOUBLE_EQ(pair.friction[1], 0.05);
    EXPECT_DOUBLE_EQ(pair.friction[2], 0.01);
    EXPECT_EQ(pyramid_edge_count(pair.condim), 6);
  }
}

TEST(ContactMaterial, ObjectAgainstTableKeepsTheDefaults) {
  // object vs table: solref (0.02, 1), solimp (0.9, 0.95, 0.001), condim 3; Slide's friction max.
  ContactMaterial puck;
  puck.friction[0] = 0.1;
  ContactMaterial table;
  table.friction[0] = 0.1;
  const ContactPairParameters pair = mix_contact_materials(puck, table);
  EXPECT_DOUBLE_EQ(pair.soft.time_constant_s, 0.02);
  EXPECT_DOUBLE_EQ(pair.soft.impedance_min, 0.9);
  EXPECT_DOUBLE_EQ(pair.soft.impedance_max, 0.95);
  EXPECT_DOUBLE_EQ(pair.friction[0], 0.1);
  EXPECT_DOUBLE_EQ(mix_contact_materials(puck, mujoco_finger_geom_material()).friction[0], 1.0);
  EXPECT_EQ(pyramid_edge_count(pair.condim), 4);
  EXPECT_EQ(pyramid_edge_count(1), 1);
}

TEST(ContactMaterial, SolmixWeighsTheParameters) {
  ContactMaterial a = mujoco_robot_geom_material();
  ContactMaterial b;
  a.solmix = 3.0;  // a weighs 3/4
  EXPECT_DOUBLE_EQ(mix_contact_materials(a, b).soft.time_constant_s, 0.75 * 0.01 + 0.25 * 0.02);
  a.solmix = 0.0;  // only b's
  EXPECT_DOUBLE_EQ(mix_contact_materials(a, b).soft.time_constant_s, 0.02);
  b.solmix = 0.0;  // neither: halves
  EXPECT_DOUBLE_EQ(mix_contact_materials(a, b).soft.time_constant_s, 0.015);
}

TEST(ContactMaterial, PyramidRegulariserIsMujocos) {
  // R = 2 mu^2 (1 - d)/d (1 + mu^2) w: every edge of the pyramid, impratio 1.
  ContactPairParameters pair;
  pair.friction = {1.0, 0.05, 0.01};
  pair.condim = 4;
  const double d = 0.963;
  const double w = 0.0567;
  EXPECT_NEAR(pyramid_edge_regulariser(pair, d, w), 4.0 * (1 - d) / d * w, 1e-15);
  pair.friction[0] = 0.1;
  EXPECT_NEAR(pyramid_edge_regulariser(pair, d, w), 2 * 0.01 * (1 - d) / d * w * 1.01, 1e-15);
  pair.condim = 1;
  EXPECT_NEAR(pyramid_edge_regulariser(pair, d, w), (1 - d) / d * w, 1e-15);
}

TEST(ContactMaterial, PyramidEdgesAreMujocosInOrder) {
  // A finger on the table: condim 4, mu 1, torsion 0.05; the tangents along world y and x.
  ContactPairParameters pair;
  pair.friction = {1.0, 0.05, 0.01};
  pair.condim = 4;
  const Eigen::Vector3d n(0, 0, 1);
  const std::array<Eigen::Vector3d, 2> t = contact_frame_tangents(n);
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const std::array<PyramidEdge, 6> expected = {{{n + t[0], zero},
                                                {n - t[0], zero},
                                                {n + t[1], zero},
                                                {n - t[1], zero},
                                                {n, 0.05 * n},
                                                {n, -0.05 * n}}};
  ASSERT_EQ(pyramid_edge_count(pair.condim), 6);
  for (int k = 0; k < 6; ++k) {
    const PyramidEdge edge = pyramid_edge(pair, k, n, t);
    EXPECT_TRUE(edge.linear.isApprox(expected[k].linear, 1e-15)) << k;
    EXPECT_TRUE((edge.angular - expected[k].angular).isZero(1e-15)) << k;
  }
  // Rolling (condim 6) about the tangents; frictionless: the normal alone.
  pair.condim = 6;
  ASSERT_EQ(pyramid_edge_count(pair.condim), 10);
  EXPECT_TRUE(pyramid_edge(pair, 7, n, t).angular.isApprox(-0.01 * t[0], 1e-15));
  EXPECT_TRUE(pyramid_edge(pair, 8, n, t).angular.isApprox(0.01 * t[1], 1e-15));
  pair.condim = 1;
  EXPECT_TRUE(pyramid_edge(pair, 0, n, t).linear.isApprox(n, 1e-15));
}

TEST(ContactMaterial, TangentsCompleteTheNormal) {
  for (const Eigen::Vector3d& n : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, -1),
                                   Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0.6, 0.0, 0.8)}) {
    const auto t = contact_frame_tangents(n);
    EXPECT_NEAR(t[0].norm(), 1.0, 1e-12);
    EXPECT_NEAR(t[1].norm(), 1.0, 1e-12);
    EXPECT_NEAR(t[0].dot(n), 0.0, 1e-12);
    EXPECT_NEAR(t[1].dot(n), 0.0, 1e-12);
    EXPECT_NEAR(t[0].dot(t[1]), 0.0, 1e-12);
  }
  // On the table the edges lie along world y and x (MuJoCo's mju_makeFrame).
  const auto t = contact_frame_tangents(Eigen::Vector3d(0, 0, 1));
  EXPECT_NEAR(std::abs(t[0].y()), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(t[1].x()), 1.0, 1e-12);
}

}  // namespace
}  // namespace nsr::sim
