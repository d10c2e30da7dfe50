#pragma once
// MuJoCo's soft-constraint model (solref, solimp) and how one of its rows is posed to Bullet's
// sequential-impulse solver.
//
// MuJoCo solves each constraint row for an impulse lambda = (v_target - J v) / R with a
// regulariser R = (1 - d) / d * A (A = J M^-1 J^T, d = impedance in (0, 1)) and a reference
// acceleration a_ref = -b J v - k d r (r = violation). Bullet's solver does exactly that for a
// row whose m_cfm and m_jacDiagABInv are set as in pose_soft_row() below, so a Bullet row can
// carry a MuJoCo soft constraint (docs/physics.md).

struct btMultiBodySolverConstraint;

namespace nsr::sim {

// MuJoCo's solref (time constant, damping ratio) and solimp (d0, dwidth, width, midpoint, power).
struct SoftConstraintParameters {
  double time_constant_s = 0.02;
  double damping_ratio = 1.0;
  double impedance_min = 0.9;      // d at zero violation
  double impedance_max = 0.95;     // d at violations beyond `width`
  double impedance_width = 0.001;  // m or rad
  double impedance_midpoint = 0.5;
  double impedance_power = 2.0;

  // Impedance d(r) of MuJoCo's getimpedance().
  double impedance(double violation) const;
  // Stiffness k = 1 / (dmax^2 tau^2 zeta^2) and damping b = 2 / (dmax tau).
  double stiffness() const;
  double damping() const;
};

// Turns a row already filled by btMultiBodyConstraint::fillMultiBodyConstraint (with
// relaxation 1 and no positional error) into a soft row: target velocity `v_target`,
// regulariser `regulariser` (impulse per unit velocity), given the row's velocity `v_now` seen by
// the solver. A (the row's inverse effective mass) is read from the filled row.
void pose_soft_row(btMultiBodySolverConstraint& row, double v_target, double v_now,
                   double regulariser);

// The row's A = J M^-1 J^T, read from a row filled with relaxation 1.
double row_inverse_mass(const btMultiBodySolverConstraint& row);

}  // namespace nsr::sim
