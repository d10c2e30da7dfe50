#include "sim/contact_material.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace nsr::sim {
namespace {

constexpr double kMinValue = 1e-15;    // MuJoCo's mjMINVAL
constexpr double kMinFriction = 1e-5;  // MuJoCo's mjMINMU

}  // namespace

// ---------------------------------------------------------------------------------------------
// The Fetch scenes' robot geoms
// ---------------------------------------------------------------------------------------------

ContactMaterial mujoco_robot_geom_material() {
  ContactMaterial material;
  material.soft.time_constant_s = 0.01;
  material.soft.damping_ratio = 1.0;
  material.soft.impedance_min = 0.99;
  material.soft.impedance_max = 0.99;
  material.soft.impedance_width = 0.01;
  material.margin_m = 0.001;
  return material;
}

ContactMaterial mujoco_finger_geom_material() {
  ContactMaterial material = mujoco_robot_geom_material();
  material.friction = {1.0, 0.05, 0.01};
  material.condim = 4;
  return material;
}

// ---------------------------------------------------------------------------------------------
// Mixing
// ---------------------------------------------------------------------------------------------

ContactPairParameters mix_contact_materials(const ContactMaterial& a, const ContactMaterial& b) {
  ContactPairParameters pair;
  for (int i = 0; i < 3; ++i)
    pair.friction[i] = std::max({a.friction[i], b.friction[i], kMinFriction});
  pair.condim = std::max(a.condim, b.condim);
  pair.margin_m = std::max(a.margin_m, b.margin_m);

  // The weight of a's parameters (MuJoCo: 0.5 when both solmix vanish, else the non-vanishing).
  double mix = 0.5;
  if (a.solmix >= kMinValue && b.solmix >= kMinValue)
    mix = a.solmix / (a.solmix + b.solmix);
  else if (a.solmix < kMinValue && b.solmix >= kMinValue)
    mix = 0.0;
  else if (a.solmix >= kMinValue && b.solmix < kMinValue)
    mix = 1.0;
  auto blend = [mix](double x, double y) { return mix * x + (1.0 - mix) * y; };
  const SoftConstraintParameters& sa = a.soft;
  const SoftConstraintParameters& sb = b.soft;
  pair.soft.time_constant_s = blend(sa.time_constant_s, sb.time_constant_s);
  pair.soft.damping_ratio = blend(sa.damping_ratio, sb.damping_ratio);
  pair.soft.impedance_min = blend(sa.impedance_min, sb.impedance_min);
  pair.soft.impedance_max = blend(sa.impedance_max, sb.impedance_max);
  pair.soft.impedance_width = blend(sa.impedance_width, sb.impedance_width);
  pair.soft.impedance_midpoint = blend(sa.impedance_midpoint, sb.impedance_midpoint);
  pair.soft.impedance_power = blend(sa.impedance_power, sb.impedance_power);
  return pair;
}

// ---------------------------------------------------------------------------------------------
// The pyramid
// ---------------------------------------------------------------------------------------------

std::array<Eigen::Vector3d, 2> contact_frame_tangents(const Eigen::Vector3d& normal) {
  Eigen::Vector3d y =
      std::abs(normal.y()) < 0.5 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
  y = (y - normal * normal.dot(y)).normalized();
  return {y, normal.cross(y)};
}

int pyramid_edge_count(int condim) { return condim <= 1 ? 1 : 2 * (condim - 1); }

PyramidEdge pyramid_edge(const ContactPairParameters& pair, int k, const Eigen::Vector3d& normal,
                         const std::array<Eigen::Vector3d, 2>& tangents) {
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  if (pair.condim <= 1) return {normal, zero};
  const double sign = k % 2 == 0 ? 1.0 : -1.0;  // each pair of opposite edges
  switch (k / 2) {
    case 0:  // sliding along t1
      return {normal + sign * pair.friction[0] * tangents[0], zero};
    case 1:  // sliding along t2
      return {normal + sign * pair.friction[0] * tangents[1], zero};
    case 2:  // torsion about the normal
      return {normal, sign * pair.friction[1] * normal};
    case 3:  // rolling about t1
      return {normal, sign * pair.friction[2] * tangents[0]};
    default:  // rolling about t2
      return {normal, sign * pair.friction[2] * tangents[1]};
  }
}

double pyramid_edge_regulariser(const ContactPairParameters& pair, double impedance,
                                double inverse_weight) {
  const double per_weight = (1.0 - impedance) / impedance;
  if (pair.condim <= 1) return std::max(kMinValue, per_weight * inverse_weight);
  const double mu = pair.friction[0];
  // The normal's R uses diagApprox = w (1 + mu^2); every edge gets 2 mu^2 times that.
  const double normal = std::max(kMinValue, per_weight * inverse_weight * (1.0 + mu * mu));
  return 2.0 * mu * mu * normal;
}

}  // namespace nsr::sim
