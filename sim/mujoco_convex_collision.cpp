#include "sim/mujoco_convex_collision.h"

#include <ccd/ccd.h>

#include <cmath>

namespace nsr::sim {
namespace {

constexpr double kMinVal = 1e-15;  // MuJoCo's mjMINVAL

// mju_sign: 0 at 0.
double sign(double x) { return x < 0 ? -1.0 : (x > 0 ? 1.0 : 0.0); }

// A geom and the pair's margin, as MuJoCo's mjtCCD object hands them to libccd.
struct CcdObject {
  const MujocoConvexGeom* geom;
  double margin_m;
};

void ccd_support(const void* object, const ccd_vec3_t* direction, ccd_vec3_t* result) {
  const CcdObject& o = *static_cast<const CcdObject*>(object);
  const Eigen::Vector3d p_W = mujoco_support_point(
      *o.geom, Eigen::Vector3d(direction->v[0], direction->v[1], direction->v[2]), o.margin_m);
  for (int i = 0; i < 3; ++i) result->v[i] = p_W[i];
}

// MuJoCo's interior point of a geom: its centre.
void ccd_centre(const void* object, ccd_vec3_t* result) {
  const CcdObject& o = *static_cast<const CcdObject*>(object);
  for (int i = 0; i < 3; ++i) result->v[i] = o.geom->p_WG[i];
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Support points
// ---------------------------------------------------------------------------------------------

Eigen::Vector3d mujoco_support_point(const MujocoConvexGeom& geom, const Eigen::Vector3d& d_W,
                                     double margin_m) {
  // The direction in the geom's frame; the farthest point of the shape along it.
  const Eigen::Vector3d d_G = geom.R_WG.transpose() * d_W;
  Eigen::Vector3d p_G;
  if (geom.kind == MujocoConvexGeom::Kind::kBox) {
    for (int i = 0; i < 3; ++i) p_G[i] = sign(d_G[i]) * geom.size[i];
  } else {
    // The circle's point along d's xy part (its centre where d is along the axis), and the flat
    // end d points to.
    const double n_xy = std::sqrt(d_G.x() * d_G.x() + d_G.y() * d_G.y());
    if (n_xy > kMinVal) {
      p_G.x() = d_G.x() / n_xy * geom.size[0];
      p_G.y() = d_G.y() / n_xy * geom.size[0];
    } else {
      p_G.x() = p_G.y() = 0.0;
    }
    p_G.z() = sign(d_G.z()) * geom.size[1];
  }
  // Half the pair's margin on each geom.
  p_G += d_G * (0.5 * margin_m);
  return geom.R_WG * p_G + geom.p_WG;
}

// ---------------------------------------------------------------------------------------------
// The normal on a round wall
// ---------------------------------------------------------------------------------------------

std::optional<Eigen::Vector3d> mujoco_round_wall_normal(const MujocoConvexGeom& geom,
                                                        const Eigen::Vector3d& p_WC) {
  if (geom.kind != MujocoConvexGeom::Kind::kCylinder) return std::nullopt;
  const Eigen::Vector3d p_G = geom.R_WG.transpose() * (p_WC - geom.p_WG);
  const double radius = geom.size[0];
  const double half_height = geom.size[1];
  // Near a flat end: MPR's normal stands.
  if (std::abs(p_G.z()) > 0.95 * half_height) return std::nullopt;
  const double to_flat = std::abs(half_height - std::abs(p_G.z()));
  const double to_round = std::abs(radius - std::sqrt(p_G.x() * p_G.x() + p_G.y() * p_G.y()));
  if (to_flat < 0.25 * to_round) return std::nullopt;
  Eigen::Vector3d n_G(p_G.x(), p_G.y(), 0.0);
  const double norm = n_G.norm();
  n_G = norm < kMinVal ? Eigen::Vector3d::UnitX() : Eigen::Vector3d(n_G / norm);
  return Eigen::Vector3d(geom.R_WG * n_G);
}

// ---------------------------------------------------------------------------------------------
// The contact
// ---------------------------------------------------------------------------------------------

std::optional<MujocoConvexContact> mujoco_convex_contact(const MujocoConvexGeom& geom1,
                                                         const MujocoConvexGeom& geom2,
                                                         double margin_m) {
  const CcdObject object1{&geom1, margin_m};
  const CcdObject object2{&geom2, margin_m};
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = &ccd_support;
  ccd.support2 = &ccd_support;
  ccd.center1 = &ccd_centre;
  ccd.center2 = &ccd_centre;
  ccd.mpr_tolerance = 1e-6;  // MuJoCo's defaults (mjOption mpr_tolerance, mpr_iterations)
  ccd.max_iterations = 50;
  ccd_real_t depth = 0;
  ccd_vec3_t direction, position;
  if (ccdMPRPenetration(&object1, &object2, &ccd, &depth, &direction, &position) != 0)
    return std::nullopt;
  const Eigen::Vector3d dir_W(direction.v[0], direction.v[1], direction.v[2]);
  if (dir_W.isZero(0.0)) return std::nullopt;  // touching without a normal: no contact
  MujocoConvexContact contact;
  contact.distance_m = margin_m - depth;
  contact.p_WC = Eigen::Vector3d(position.v[0], position.v[1], position.v[2]);
  contact.normal_W = dir_W.normalized();
  // mjc_fixNormal: each geom's round-wall normal (geom 2's turned to point from geom 1 to 2),
  // their average where both have one.
  const std::optional<Eigen::Vector3d> n1 = mujoco_round_wall_normal(geom1, contact.p_WC);
  const std::optional<Eigen::Vector3d> n2 = mujoco_round_wall_normal(geom2, contact.p_WC);
  if (n1 && n2)
    contact.normal_W = (*n1 - *n2).normalized();
  else if (n1)
    contact.normal_W = *n1;
  else if (n2)
    contact.normal_W = -*n2;
  return contact;
}

}  // namespace nsr::sim
