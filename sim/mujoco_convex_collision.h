#pragma once
// MuJoCo 2.2's general convex collision (mjc_Convex): one contact per pair of geoms, found by
// libccd's MPR with MuJoCo's support functions, and its normal fix for round walls
// (mjc_fixNormal).
//
// MuJoCo collides the geom pairs it has no special function for (a cylinder with a box, a mesh
// with a box or a mesh) as two general convex shapes: libccd's ccdMPRPenetration, started from
// the geoms' centres, with each geom's support point pushed out by half the pair's margin, gives
// a depth, a direction and a point (midway through the overlap). That is one contact, not a
// patch: a puck pressed by a finger's edge is touched at one point whose place wanders with the
// portal MPR ends on. Where that point lies on a cylinder's round wall, mjc_fixNormal replaces
// the normal by the wall's radial direction through it. Both decide which way a struck puck
// leaves (docs/physics.md).

#include <Eigen/Core>
#include <optional>

namespace nsr::sim {

// A MuJoCo geom as its convex shape in world: a box or a cylinder (along its local z), its size
// without margin (MuJoCo's geom_size).
struct MujocoConvexGeom {
  enum class Kind { kBox, kCylinder };
  Kind kind = Kind::kBox;
  Eigen::Matrix3d R_WG = Eigen::Matrix3d::Identity();  // orientation (MuJoCo's geom_xmat)
  Eigen::Vector3d p_WG = Eigen::Vector3d::Zero();      // centre (geom_xpos)
  // Box: half extents; cylinder: (radius, half-height, unused).
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
};

// One MuJoCo contact of two geoms.
struct MujocoConvexContact {
  double distance_m = 0.0;   // MuJoCo's con->dist: the pair's margin less the MPR depth
  Eigen::Vector3d p_WC;      // the contact point (con->pos)
  Eigen::Vector3d normal_W;  // unit normal from geom 1 to geom 2 (con->frame[0:3])
};

// The point of `geom` farthest along the world direction `d_W`, pushed out by d_W * margin / 2
// (MuJoCo's mjccd_support; a box's face centre where a component of d is exactly 0, as
// mju_sign gives it).
Eigen::Vector3d mujoco_support_point(const MujocoConvexGeom& geom, const Eigen::Vector3d& d_W,
                                     double margin_m);

// MuJoCo's mjc_Convex of geom 1 and geom 2 (MuJoCo orders a pair by geom type: sphere, capsule,
// ellipsoid, cylinder, box, mesh) for the pair's margin: the contact if their margin-grown shapes
// overlap and MPR finds a normal (tolerance 1e-6, 50 iterations: MuJoCo's defaults), with its
// normal fixed by mjc_fixNormal; none otherwise.
std::optional<MujocoConvexContact> mujoco_convex_contact(const MujocoConvexGeom& geom1,
                                                         const MujocoConvexGeom& geom2,
                                                         double margin_m);

// mjc_fixNormal's rule for one geom: where the contact point p_WC lies on a cylinder's round
// wall (not within 5 % of its half-height from a flat end, and not four times closer to the flat
// end than to the round wall), the wall's outward radial direction through it; none otherwise
// (a box keeps MPR's normal).
std::optional<Eigen::Vector3d> mujoco_round_wall_normal(const MujocoConvexGeom& geom,
                                                        const Eigen::Vector3d& p_WC);

}  // namespace nsr::sim
