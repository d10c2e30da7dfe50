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
#include <vector>

namespace nsr::sim {

class PrimalNewtonSolver {
 public:
  // The problem: n dofs, r rows. resize() sets the sizes; the arrays' first r rows are then
  // filled in place. The row arrays only grow (to at least r rows), so that a problem whose row
  // count changes from one substep to the next allocates nothing once it has had its largest.
  void resize(int dofs, int rows);
  int dofs() const { return dofs_; }
  int rows() const { return rows_; }

  Eigen::MatrixXd mass;       // M (n x n, symmetric positive definite)
  Eigen::MatrixXd jacobian;   // J (its first r rows; n columns)
  Eigen::VectorXd target;     // b (first r)
  Eigen::VectorXd stiffness;  // D = 1 / R (first r, > 0)
  Eigen::VectorXd lower;      // impulse bounds (first r; -inf / 0 / +inf as the row is)
  Eigen::VectorXd upper;

  // Minimises f from x (the start, e.g. the warm-started velocity change; overwritten with the
  // minimiser). Returns the Newton iterations taken (at most max_iterations).
  int solve(Eigen::VectorXd& x, int max_iterations = 20);
  // The rows' impulses lambda at the last solve's x (the first r entries).
  const Eigen::VectorXd& impulses() const { return impulses_; }

 private:
  // The rows' nonzero Jacobian entries (a contact's row moves its two bodies' dofs only): row i's
  // are entries row_begin_[i] .. row_begin_[i + 1] - 1 of nonzero_dof_ and nonzero_value_.
  void collect_nonzeros();
  // y = J x over the nonzero entries (x of n entries, y of r).
  void multiply_jacobian(const double* x, double* y) const;
  // lambda and whether each row is inside its bounds, for row velocities y = J x.
  void row_impulses(const Eigen::VectorXd& y, Eigen::VectorXd& lambda,
                    Eigen::VectorXd& active) const;
  // hessian_lower_ <- the lower triangle of M + J^T diag(D active) J; then its Cholesky factor
  // in place. False where the Hessian is not positive definite (a non-finite problem).
  bool factor_hessian();
  // v <- H^-1 v through the factor of factor_hessian (v of n entries).
  void solve_hessian(double* v) const;

  int dofs_ = 0;
  int rows_ = 0;
  std::vector<int> row_begin_;            // r + 1
  std::vector<int> nonzero_dof_;          // grows to the largest r x n seen
  std::vector<double> nonzero_value_;     // the entries of nonzero_dof_
  std::vector<double> hessian_lower_;     // n x n row-major: H's lower triangle, then its factor L
  std::vector<double> inverse_diagonal_;  // 1 / L_ii
  std::vector<int> first_nonzero_;        // per row of H (and L): its first nonzero column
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
};

}  // namespace nsr::sim
