#include "sim/single_point_contact.h"

#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <ccd/ccd.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>

#include "sim/bullet_conversions.h"
#include "sim/contact_material.h"

namespace nsr::sim {
namespace {

// ---------------------------------------------------------------------------------------------
// MuJoCo's convex shapes for libccd
// ---------------------------------------------------------------------------------------------

// A box or a cylinder (along local z) in world, as MuJoCo's mjCCDObj describes a geom.
struct ConvexShape {
  enum class Kind { kBox, kCylinder } kind;
  Eigen::Matrix3d R_WS;       // orientation
  Eigen::Vector3d p_WS;       // centre
  Eigen::Vector3d size;       // box: half extents; cylinder: (radius, half-height, unused)
};

// MuJoCo's support functions: the point of the shape farthest along a direction (in world).
void support(const void* object, const ccd_vec3_t* direction, ccd_vec3_t* result) {
  const ConvexShape& shape = *static_cast<const ConvexShape*>(object);
  const Eigen::Vector3d d_S =
      shape.R_WS.transpose() * Eigen::Vector3d(direction->v[0], direction->v[1], direction->v[2]);
  Eigen::Vector3d p_S;
  if (shape.kind == ConvexShape::Kind::kBox) {
    for (int i = 0; i < 3; ++i) p_S[i] = d_S[i] >= 0 ? shape.size[i] : -shape.size[i];
  } else {
    constexpr double kMinVal = 1e-15;  // MuJoCo's mjMINVAL
    const double n2 = d_S.x() * d_S.x() + d_S.y() * d_S.y();
    const double scale = n2 >= kMinVal * kMinVal ? shape.size[0] / std::sqrt(n2) : 0.0;
    p_S = Eigen::Vector3d(scale * d_S.x(), scale * d_S.y(),
                          d_S.z() >= 0 ? shape.size[1] : -shape.size[1]);
  }
  const Eigen::Vector3d p_W = shape.R_WS * p_S + shape.p_WS;
  for (int i = 0; i < 3; ++i) result->v[i] = p_W[i];
}

// MuJoCo's interior point of a geom: its centre.
void centre(const void* object, ccd_vec3_t* result) {
  const ConvexShape& shape = *static_cast<const ConvexShape*>(object);
  for (int i = 0; i < 3; ++i) result->v[i] = shape.p_WS[i];
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The small complementarity problem
// ---------------------------------------------------------------------------------------------

Eigen::Vector4d solve_small_lcp(const Eigen::Matrix4d& M, const Eigen::Vector4d& c) {
  // For a positive definite M the solution is unique: the active set S whose solution of
  // M_SS f_S = c_S is >= 0 while every inactive row has w_i = (M f)_i - c_i >= 0. Sets are tried
  // in a fixed order (most rows first), so the result is deterministic.
  constexpr double kTolerance = 1e-12;
  for (int count = 4; count >= 1; --count) {
    for (int mask = 15; mask >= 1; --mask) {
      if (__builtin_popcount(static_cast<unsigned>(mask)) != count) continue;
      int rows[4];
      int n = 0;
      for (int i = 0; i < 4; ++i)
        if (mask & (1 << i)) rows[n++] = i;
      Eigen::Matrix4d M_SS = Eigen::Matrix4d::Identity();
      Eigen::Vector4d c_S = Eigen::Vector4d::Zero();
      for (int a = 0; a < n; ++a) {
        c_S[a] = c[rows[a]];
        for (int b = 0; b < n; ++b) M_SS(a, b) = M(rows[a], rows[b]);
      }
      const Eigen::Vector4d f_S = M_SS.ldlt().solve(c_S);
      Eigen::Vector4d f = Eigen::Vector4d::Zero();
      bool feasible = true;
      for (int a = 0; a < n; ++a) {
        if (f_S[a] < -kTolerance) feasible = false;
        f[rows[a]] = std::max(0.0, f_S[a]);
      }
      if (!feasible) continue;
      const Eigen::Vector4d w = M * f - c;
      for (int i = 0; i < 4 && feasible; ++i)
        if (!(mask & (1 << i)) && w[i] < -kTolerance * (1.0 + std::abs(c[i]))) feasible = false;
      if (feasible) return f;
    }
  }
  return Eigen::Vector4d::Zero();  // no row pushes (every c_i <= 0)
}

// ---------------------------------------------------------------------------------------------
// Construction
// ---------------------------------------------------------------------------------------------

SinglePointContact::SinglePointContact(PhysicsWorld& world, btRigidBody& cylinder,
                                       btRigidBody& box,
                                       const SinglePointContactGeometry& geometry,
                                       const SinglePointContactParameters& parameters)
    : world_(world),
      cylinder_(cylinder),
      box_(box),
      geometry_(geometry),
      parameters_(parameters) {
  world_.exclude_collision_pair(&cylinder_, &box_);
  world_.add_substep_listener(this);
}

SinglePointContact::~SinglePointContact() { world_.remove_substep_listener(this); }

// ---------------------------------------------------------------------------------------------
// One substep's contact
// ---------------------------------------------------------------------------------------------

void SinglePointContact::before_substep(double dt_s) {
  active_ = false;

  // The contact, as MuJoCo's mjc_Convex finds it: the cylinder A is geom 1, the box B geom 2.
  const Eigen::Isometry3d X_WA = to_eigen(cylinder_.getWorldTransform());
  const Eigen::Isometry3d X_WB = to_eigen(box_.getWorldTransform());
  const ConvexShape cylinder_shape{
      ConvexShape::Kind::kCylinder, X_WA.linear(), X_WA.translation(),
      Eigen::Vector3d(geometry_.cylinder_radius_m, geometry_.cylinder_half_height_m, 0.0)};
  const ConvexShape box_shape{ConvexShape::Kind::kBox, X_WB.linear(), X_WB.translation(),
                              geometry_.box_half_extents_m};
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = &support;
  ccd.support2 = &support;
  ccd.center1 = &centre;
  ccd.center2 = &centre;
  ccd.mpr_tolerance = 1e-6;  // MuJoCo's defaults
  ccd.max_iterations = 50;
  ccd_real_t depth = 0;
  ccd_vec3_t direction, position;
  if (ccdMPRPenetration(&cylinder_shape, &box_shape, &ccd, &depth, &direction, &position) != 0)
    return;
  const Eigen::Vector3d dir_W(direction.v[0], direction.v[1], direction.v[2]);
  if (dir_W.isZero(0.0)) return;  // touching without a normal: no contact, as MuJoCo
  distance_m_ = -depth;
  if (!(distance_m_ < 0.0)) return;
  active_ = true;
  p_WC_ = Eigen::Vector3d(position.v[0], position.v[1], position.v[2]);
  // MuJoCo's normal points from geom 1 to geom 2; the box pushes the cylinder the other way.
  normal_W_ = -dir_W.normalized();
  const std::array<Eigen::Vector3d, 2> t_W = contact_frame_tangents(dir_W.normalized());
  const Eigen::Vector3d r_W = p_WC_ - X_WA.translation();

  // MuJoCo's pyramidal regulariser from the body's invweight0 (1/m for a free body; the static
  // box adds nothing), the impedance of the penetration, and solref's stiffness and damping.
  const double mu = parameters_.friction;
  const SoftConstraintParameters& soft = parameters_.soft;
  const double d = soft.impedance(distance_m_);
  const double inverse_mass = cylinder_.getInvMass();
  const double regulariser = 2.0 * mu * mu * (1.0 - d) / d * inverse_mass * (1.0 + mu * mu);
  const double k = soft.stiffness();
  const double b = soft.damping();

  // The rows: edge e's Jacobian is (edge, r x edge) on the cylinder's (v, w).
  const Eigen::Vector3d v_W = to_eigen(cylinder_.getLinearVelocity());
  const Eigen::Vector3d w_W = to_eigen(cylinder_.getAngularVelocity());
  const Eigen::Vector3d v_free_W = v_W + dt_s * to_eigen(cylinder_.getGravity());
  const Eigen::Matrix3d I_inv_W = to_eigen(cylinder_.getInvInertiaTensorWorld());
  const std::array<Eigen::Vector3d, kEdges> tangent_W = {t_W[0], -t_W[0], t_W[1], -t_W[1]};
  std::array<Eigen::Vector3d, kEdges> edges_W;    // the edge directions n +- mu t
  std::array<Eigen::Vector3d, kEdges> angular_W;  // r x edge
  Eigen::Vector4d c;
  for (int e = 0; e < kEdges; ++e) {
    edges_W[e] = normal_W_ + mu * tangent_W[e];
    angular_W[e] = r_W.cross(edges_W[e]);
    const double v_edge = edges_W[e].dot(v_W) + angular_W[e].dot(w_W);
    const double a_ref = -b * v_edge - k * d * distance_m_;
    const double v_target = v_edge + dt_s * a_ref;
    c[e] = v_target - (edges_W[e].dot(v_free_W) + angular_W[e].dot(w_W));
  }
  Eigen::Matrix4d A_plus_R;
  for (int i = 0; i < kEdges; ++i)
    for (int j = 0; j < kEdges; ++j)
      A_plus_R(i, j) = inverse_mass * edges_W[i].dot(edges_W[j]) +
                       angular_W[i].dot(I_inv_W * angular_W[j]) + (i == j ? regulariser : 0.0);

  const Eigen::Vector4d impulses = solve_small_lcp(A_plus_R, c);

  // Apply the impulse at the contact point through M + dt D (MuJoCo's implicit damping); Bullet
  // adds gravity and the other contacts after.
  Eigen::Vector3d impulse_W = Eigen::Vector3d::Zero();
  for (int e = 0; e < kEdges; ++e) impulse_W += impulses[e] * edges_W[e];
  const double damping_step = dt_s * parameters_.cylinder_damping;
  const double mass = 1.0 / inverse_mass;
  const Eigen::Vector3d delta_v_W = impulse_W / (mass + damping_step);
  const Eigen::Matrix3d R_WA = X_WA.linear();
  const Eigen::Vector3d I_inv_A = to_eigen(cylinder_.getInvInertiaDiagLocal());
  Eigen::Vector3d delta_w_A = R_WA.transpose() * r_W.cross(impulse_W);
  for (int i = 0; i < 3; ++i)
    delta_w_A[i] = I_inv_A[i] > 0 ? delta_w_A[i] / (1.0 / I_inv_A[i] + damping_step) : 0.0;
  cylinder_.setLinearVelocity(to_bullet(Eigen::Vector3d(v_W + delta_v_W)));
  cylinder_.setAngularVelocity(to_bullet(Eigen::Vector3d(w_W + R_WA * delta_w_A)));
}

}  // namespace nsr::sim
