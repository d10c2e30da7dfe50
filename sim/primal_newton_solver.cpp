#include "sim/primal_newton_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace nsr::sim {

void PrimalNewtonSolver::resize(int dofs, int rows) {
  if (dofs != dofs_ || jacobian.rows() < rows) {
    // New storage only for new dofs or more rows than ever (then half as many again).
    const int capacity =
        dofs != dofs_ ? rows : std::max<int>(rows, static_cast<int>(jacobian.rows()) * 3 / 2);
    mass.resize(dofs, dofs);
    jacobian.resize(capacity, dofs);
    target.resize(capacity);
    stiffness.resize(capacity);
    lower.resize(capacity);
    upper.resize(capacity);
    impulses_.resize(capacity);
    active_.resize(capacity);
    row_velocity_.resize(capacity);
    row_step_.resize(capacity);
    trial_.resize(capacity);
    trial_active_.resize(capacity);
    row_begin_.resize(capacity + 1);
    nonzero_dof_.resize(static_cast<std::size_t>(capacity) * dofs);
    nonzero_value_.resize(static_cast<std::size_t>(capacity) * dofs);
    gradient_.resize(dofs);
    step_.resize(dofs);
    mass_x_.resize(dofs);
    mass_step_.resize(dofs);
    hessian_lower_.resize(static_cast<std::size_t>(dofs) * dofs);
    inverse_diagonal_.resize(dofs);
    first_nonzero_.resize(dofs);
  }
  dofs_ = dofs;
  rows_ = rows;
}

void PrimalNewtonSolver::collect_nonzeros() {
  const int n = dofs_;
  int count = 0;
  for (int i = 0; i < rows_; ++i) {
    row_begin_[i] = count;
    for (int k = 0; k < n; ++k) {
      const double value = jacobian(i, k);
      if (value == 0.0) continue;
      nonzero_dof_[count] = k;
      nonzero_value_[count] = value;
      ++count;
    }
  }
  row_begin_[rows_] = count;
}

void PrimalNewtonSolver::multiply_jacobian(const double* x, double* y) const {
  for (int i = 0; i < rows_; ++i) {
    double sum = 0.0;
    for (int p = row_begin_[i]; p < row_begin_[i + 1]; ++p)
      sum += nonzero_value_[p] * x[nonzero_dof_[p]];
    y[i] = sum;
  }
}

void PrimalNewtonSolver::row_impulses(const Eigen::VectorXd& y, Eigen::VectorXd& lambda,
                                      Eigen::VectorXd& active) const {
  for (int i = 0; i < rows(); ++i) {
    const double unclamped = stiffness[i] * (target[i] - y[i]);
    lambda[i] = std::clamp(unclamped, lower[i], upper[i]);
    active[i] = (unclamped > lower[i] && unclamped < upper[i]) ? 1.0 : 0.0;
  }
}

bool PrimalNewtonSolver::factor_hessian() {
  const int n = dofs_;
  double* H = hessian_lower_.data();
  for (int a = 0; a < n; ++a)
    for (int b = 0; b <= a; ++b) H[a * n + b] = mass(a, b);
  // + D_i J_i^T J_i over each active row's nonzero entries (in increasing dof order, so that
  // entry q <= p lies in the lower triangle).
  for (int i = 0; i < rows_; ++i) {
    if (active_[i] == 0.0) continue;
    for (int p = row_begin_[i]; p < row_begin_[i + 1]; ++p) {
      double* H_a = H + nonzero_dof_[p] * n;
      const double weighted = stiffness[i] * nonzero_value_[p];
      for (int q = row_begin_[i]; q <= p; ++q) H_a[nonzero_dof_[q]] += weighted * nonzero_value_[q];
    }
  }
  // Each row's envelope: its first nonzero column. L has H's envelope (the fill stays within
  // it), so entries before it are 0 and skipped: the bodies' blocks (the robot, each free body)
  // are factored apart where no row couples them.
  for (int a = 0; a < n; ++a) {
    int first = 0;
    while (first < a && H[a * n + first] == 0.0) ++first;
    first_nonzero_[a] = first;
  }
  // Cholesky-Banachiewicz in place, row by row: L_ab = (H_ab - sum_k<b L_ak L_bk) / L_bb.
  for (int a = 0; a < n; ++a) {
    double* L_a = H + a * n;
    for (int b = first_nonzero_[a]; b <= a; ++b) {
      const double* L_b = H + b * n;
      double sum = L_a[b];
      for (int k = std::max(first_nonzero_[a], first_nonzero_[b]); k < b; ++k)
        sum -= L_a[k] * L_b[k];
      if (a == b) {
        if (!(sum > 0.0)) return false;
        L_a[a] = std::sqrt(sum);
        inverse_diagonal_[a] = 1.0 / L_a[a];
      } else {
        L_a[b] = sum * inverse_diagonal_[b];
      }
    }
  }
  return true;
}

void PrimalNewtonSolver::solve_hessian(double* v) const {
  const int n = dofs_;
  const double* L = hessian_lower_.data();
  for (int a = 0; a < n; ++a) {  // L y = v, within the envelope
    double sum = v[a];
    for (int k = first_nonzero_[a]; k < a; ++k) sum -= L[a * n + k] * v[k];
    v[a] = sum * inverse_diagonal_[a];
  }
  for (int a = n - 1; a >= 0; --a) {  // L^T z = y, by rows: z_a, then its terms in the rows above
    v[a] *= inverse_diagonal_[a];
    for (int b = first_nonzero_[a]; b < a; ++b) v[b] -= L[a * n + b] * v[a];
  }
}

int PrimalNewtonSolver::solve(Eigen::VectorXd& x, int max_iterations) {
  const int r = rows_;
  collect_nonzeros();
  auto y = row_velocity_.head(r);
  auto q = row_step_.head(r);
  int iteration = 0;
  for (; iteration < max_iterations; ++iteration) {
    // The gradient M x - J^T lambda and the Hessian M + J^T diag(D active) J at x.
    multiply_jacobian(x.data(), row_velocity_.data());
    row_impulses(row_velocity_, impulses_, active_);
    mass_x_.noalias() = mass * x;
    gradient_ = mass_x_;
    for (int i = 0; i < r; ++i)
      for (int p = row_begin_[i]; p < row_begin_[i + 1]; ++p)
        gradient_[nonzero_dof_[p]] -= nonzero_value_[p] * impulses_[i];
    if (!factor_hessian()) break;
    step_ = -gradient_;
    solve_hessian(step_.data());
    // The exact line search: the root of the slope f'(x + a p), which increases with a
    // (piecewise linearly), by Newton's method on a kept inside a bracket.
    multiply_jacobian(step_.data(), row_step_.data());
    mass_step_.noalias() = mass * step_;
    const double curvature_mass = step_.dot(mass_step_);
    const double slope_mass = step_.dot(mass_x_);
    if (!(curvature_mass > 0)) break;
    double low = 0.0, high = std::numeric_limits<double>::infinity(), a = 1.0;
    bool search_converged = false;  // trial_ and trial_active_ are then those at x + a p
    for (int search = 0; search < 30; ++search) {
      trial_.head(r) = y + a * q;
      row_impulses(trial_, trial_, trial_active_);  // trial_ now holds lambda at x + a p
      const double slope = slope_mass + a * curvature_mass - q.dot(trial_.head(r));
      double curvature = curvature_mass;
      for (int i = 0; i < r; ++i) curvature += trial_active_[i] * stiffness[i] * q[i] * q[i];
      if (std::abs(slope) <= 1e-12 * (std::abs(slope_mass) + curvature * std::abs(a) + 1e-300)) {
        search_converged = true;
        break;
      }
      if (slope < 0)
        low = a;
      else
        high = a;
      double next = a - slope / curvature;
      if (!(next > low && next < high)) next = std::isfinite(high) ? 0.5 * (low + high) : 2.0 * a;
      if (next == a) {
        search_converged = true;
        break;
      }
      a = next;
    }
    x += a * step_;
    // Converged where every row is in the same piece of its law at the new x as at the old
    // (inside its bounds, or held at the same bound): each piece is an interval of J_i x, so the
    // row stayed in it all along the step, f is there the quadratic whose Hessian was factored,
    // and the Newton step (a = 1) is its minimiser, with gradient g + H p = 0. This saves the
    // iteration that would only confirm it. Else converged once the step is negligible.
    bool same_pieces = search_converged;
    for (int i = 0; same_pieces && i < r; ++i)
      same_pieces =
          trial_active_[i] == active_[i] && (active_[i] != 0.0 || trial_[i] == impulses_[i]);
    if (same_pieces || std::abs(a) * step_.norm() <= 1e-13 * (1.0 + x.norm())) {
      ++iteration;
      break;
    }
  }
  multiply_jacobian(x.data(), row_velocity_.data());
  row_impulses(row_velocity_, impulses_, active_);
  return iteration;
}

}  // namespace nsr::sim
