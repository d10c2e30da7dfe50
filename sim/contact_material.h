#pragma once
// MuJoCo's contact parameters of a geom, how MuJoCo mixes two geoms' parameters into a contact's,
// and the regulariser of a pyramidal friction cone's edges.
//
// MuJoCo 2.2 (engine_collision_driver.c, mj_collideGeoms): two geoms of equal priority give a
// contact with the element-wise maximum of their friction, the maximum of their condim and
// margin, and solref/solimp mixed with weight solmix1 / (solmix1 + solmix2) (0.5 for the default
// solmix 1 on both sides). engine_core_constraint.c then turns a condim-n contact into 2 (n - 1)
// pyramid edges n +- mu_k t_k, all with the same regulariser (mj_makeImpedance).

#include <Eigen/Core>
#include <array>

#include "sim/soft_constraint.h"

namespace nsr::sim {

// ---------------------------------------------------------------------------------------------
// Per geom
// ---------------------------------------------------------------------------------------------

// MuJoCo's contact parameters of one geom (here: one Bullet collider). The defaults are MuJoCo's.
struct ContactMaterial {
  // Sliding friction, torsional friction (m) and rolling friction (m).
  std::array<double, 3> friction{1.0, 0.005, 0.0001};
  // Contact dimensionality, as MuJoCo's: 1 frictionless, 3 sliding friction, 4 adds torsional
  // friction, 6 rolling friction.
  int condim = 3;
  // solref and solimp of the geom's contacts (MuJoCo's defaults: 0.02 1, 0.9 0.95 0.001 0.5 2).
  SoftConstraintParameters soft;
  // Weight of this geom's solref/solimp when mixed with another's.
  double solmix = 1.0;
  // MuJoCo's geom margin (m): contacts start at this distance. The collider's Bullet shape must be
  // grown by it (sim/urdf_loader grows the robot's shapes), so that Bullet's distance is MuJoCo's
  // less the margin.
  double margin_m = 0.0;
};

// MuJoCo's robot geoms in the Fetch scenes (class robot0:fetch, shared.xml): solref (0.01, 1),
// solimp (0.99, 0.99, 0.01), friction (1, 0.005, 0.0001), condim 3, margin 0.001.
ContactMaterial mujoco_robot_geom_material();
// MuJoCo's Fetch fingers (class robot0:fetchGripper): the robot's, with condim 4 and friction
// (1, 0.05, 0.01).
ContactMaterial mujoco_finger_geom_material();

// ---------------------------------------------------------------------------------------------
// Per contact
// ---------------------------------------------------------------------------------------------

// The parameters of a contact between two geoms.
struct ContactPairParameters {
  std::array<double, 3> friction{1.0, 0.005, 0.0001};  // sliding, torsional, rolling
  int condim = 3;
  SoftConstraintParameters soft;
  double margin_m = 0.0;
};

// MuJoCo's mixing of two geoms of equal priority (friction max, condim max, margin max,
// solref/solimp by solmix).
ContactPairParameters mix_contact_materials(const ContactMaterial& a, const ContactMaterial& b);

// MuJoCo's contact frame (mju_makeFrame): two unit tangents completing the unit normal. The
// tangent lines do not depend on the normal's sign, so neither do the pyramid's edges.
std::array<Eigen::Vector3d, 2> contact_frame_tangents(const Eigen::Vector3d& normal);

// Number of pyramid edges (solver rows) of a contact: 2 (condim - 1), 1 when frictionless.
int pyramid_edge_count(int condim);

// One edge of the pyramid: the row's Jacobian is linear . v_C + angular . w (relative velocity
// and angular velocity of the two bodies at the contact point).
struct PyramidEdge {
  Eigen::Vector3d linear;
  Eigen::Vector3d angular;
};
// Edge k < pyramid_edge_count(condim) of a contact with unit normal n and tangents t, in MuJoCo's
// order (engine_core_constraint.c, mj_instantiateContact): n + mu t1, n - mu t1, n + mu t2,
// n - mu t2, then the normal with +- torsion about it (condim 4), then +- rolling about t1 and
// t2 (condim 6).
PyramidEdge pyramid_edge(const ContactPairParameters& pair, int k, const Eigen::Vector3d& normal,
                         const std::array<Eigen::Vector3d, 2>& tangents);

// MuJoCo's regulariser R of every edge of a pyramidal contact (mj_makeImpedance with impratio 1):
//   R = 2 mu^2 (1 - d)/d (1 + mu^2) w,
// with mu the sliding friction, d the impedance at the contact's distance and w the sum of the two
// bodies' translational invweight0. A frictionless contact has R = (1 - d)/d w.
double pyramid_edge_regulariser(const ContactPairParameters& pair, double impedance,
                                double inverse_weight);

}  // namespace nsr::sim
