#pragma once
// MuJoCo's Newton solver for soft constraint rows, in the primal (velocity) form.
//
// Every row i of the solver (a contact's pyramid edge, a weld or limit row) is soft: its impulse
// lambda_i = clamp(D_i (b_i - J_i x), lower_i, upper_i), with x the velocity change of the step
// (over all moving dofs), b_i the velocity the row wants beyond the free motion and D_i = 1 / R_i
// its stiffness (R_i the regulariser). The velocity change that satisfies every row at once is the
// minimiser of the convex, piecewise quadratic
//   f(x) = 1/2 x^T M x + sum_i phi_i(J_i x),   phi_i'(y) = -clamp(D_i (b_i - y), lower_i, upper_i)
// (M x = sum_i J_i^T lambda_i at the minimum), which MuJoCo finds by Newton's method with an exact
// line search: the Hessian M + sum_(rows inside their bounds) D_i J_i^T J_i, a Cholesky factor of
// it, and a 1-D Newton search along the step. Unlike sequential impulses (a fixed number of
// Gauss-Seidel sweeps), it converges: in a few iterations, exactly once the rows that sit inside
// their bounds no longer change. See docs/physics.md ("The solver's convergence").

#include <Eigen/Dense>

namespace nsr::sim {

class PrimalNewtonSolver {
 public:
  // The problem: n dofs, r rows. Sizes are set by resize(); the arrays are then filled in place.
  void resize(int dofs, int rows);
  int dofs() const { return static_cast<int>(mass.rows()); }
  int rows() const { return static_cast<int>(jacobian.rows()); }

  Eigen::MatrixXd mass;       // M (n x n, symmetric positive definite)
  Eigen::MatrixXd jacobian;   // J (r x n)
  Eigen::VectorXd target;     // b (r)
  Eigen::VectorXd stiffness;  // D = 1 / R (r, > 0)
  Eigen::VectorXd lower;      // impulse bounds (r; -inf / 0 / +inf as the row is)
  Eigen::VectorXd upper;

  // Minimises f from x (the start, e.g. the warm-started velocity change; overwritten with the
  // minimiser). Returns the Newton iterations taken (at most max_iterations).
  int solve(Eigen::VectorXd& x, int max_iterations = 20);
  // The rows' impulses lambda at the last solve's x (r).
  const Eigen::VectorXd& impulses() const { return impulses_; }

 private:
  // lambda and whether each row is inside its bounds, for row velocities y = J x.
  void row_impulses(const Eigen::VectorXd& y, Eigen::VectorXd& lambda,
                    Eigen::VectorXd& active) const;

  Eigen::VectorXd impulses_;
  Eigen::VectorXd active_;        // 1 where a row is inside its bounds, else 0
  Eigen::VectorXd row_velocity_;  // J x
  Eigen::VectorXd row_step_;      // J p
  Eigen::VectorXd trial_;         // scratch (r)
  Eigen::VectorXd trial_active_;  // scratch (r)
  Eigen::VectorXd gradient_;
  Eigen::VectorXd step_;
  Eigen::VectorXd mass_x_;
  Eigen::VectorXd mass_step_;
  Eigen::MatrixXd hessian_;
  Eigen::MatrixXd weighted_jacobian_;  // diag(D active) J
  Eigen::LLT<Eigen::MatrixXd> factor_;
};

}  // namespace nsr::sim
