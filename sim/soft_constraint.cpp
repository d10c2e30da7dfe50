#include "sim/soft_constraint.h"

#include <BulletDynamics/Featherstone/btMultiBodySolverConstraint.h>

#include <algorithm>
#include <cmath>

namespace nsr::sim {

// ---------------------------------------------------------------------------------------------
// MuJoCo's impedance and reference acceleration
// ---------------------------------------------------------------------------------------------

double SoftConstraintParameters::impedance(double violation) const {
  constexpr double kMinImpedance = 0.0001;  // MuJoCo's mjMINIMP and mjMAXIMP
  constexpr double kMaxImpedance = 0.9999;
  const double x = std::abs(violation) / impedance_width;
  double d = impedance_max;
  if (impedance_width > 0 && x < 1.0 && impedance_min != impedance_max) {
    const double p = impedance_power;
    const double m = impedance_midpoint;
    double y;
    if (p == 1.0)
      y = x;
    else if (x <= m)
      y = std::pow(x, p) / std::pow(m, p - 1.0);
    else
      y = 1.0 - std::pow(1.0 - x, p) / std::pow(1.0 - m, p - 1.0);
    d = impedance_min + y * (impedance_max - impedance_min);
  }
  return std::clamp(d, kMinImpedance, kMaxImpedance);
}

double SoftConstraintParameters::stiffness() const {
  const double d = impedance_max;
  return 1.0 / (d * d * time_constant_s * time_constant_s * damping_ratio * damping_ratio);
}

double SoftConstraintParameters::damping() const { return 2.0 / (impedance_max * time_constant_s); }

// ---------------------------------------------------------------------------------------------
// Bullet rows
// ---------------------------------------------------------------------------------------------

double row_inverse_mass(const btMultiBodySolverConstraint& row) {
  return row.m_jacDiagABInv > 0 ? 1.0 / row.m_jacDiagABInv : 0.0;
}

void pose_soft_row(btMultiBodySolverConstraint& row, double v_target, double v_now,
                   double regulariser) {
  // The solver iterates  delta = rhs - cfm * lambda - (J dv) * jacDiagABInv, which converges to
  // (A + R) lambda = v_target - v_now  when  jacDiagABInv = 1 / (A + R),  rhs = (v_target -
  // v_now) / (A + R)  and  cfm = R / (A + R).
  const double A = row_inverse_mass(row);
  if (A <= 0) {  // a singular row (no dof moves it): disable it, as Bullet does
    row.m_jacDiagABInv = 0;
    row.m_rhs = 0;
    row.m_cfm = 0;
    return;
  }
  const double inverse = 1.0 / (A + regulariser);
  row.m_jacDiagABInv = inverse;
  row.m_rhs = (v_target - v_now) * inverse;
  row.m_rhsPenetration = 0;
  row.m_cfm = regulariser * inverse;
}

}  // namespace nsr::sim
