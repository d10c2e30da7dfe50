#include "sim/primal_newton_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace nsr::sim {

void PrimalNewtonSolver::resize(int dofs, int rows) {
  // Eigen reuses the storage when the sizes do not change (no allocation per substep then).
  mass.resize(dofs, dofs);
  jacobian.resize(rows, dofs);
  target.resize(rows);
  stiffness.resize(rows);
  lower.resize(rows);
  upper.resize(rows);
  impulses_.resize(rows);
  active_.resize(rows);
  row_velocity_.resize(rows);
  row_step_.resize(rows);
  trial_.resize(rows);
  trial_active_.resize(rows);
  gradient_.resize(dofs);
  step_.resize(dofs);
  mass_x_.resize(dofs);
  mass_step_.resize(dofs);
  hessian_.resize(dofs, dofs);
  weighted_jacobian_.resize(rows, dofs);
}

void PrimalNewtonSolver::row_impulses(const Eigen::VectorXd& y, Eigen::VectorXd& lambda,
                                      Eigen::VectorXd& active) const {
  for (int i = 0; i < rows(); ++i) {
    const double unclamped = stiffness[i] * (target[i] - y[i]);
    lambda[i] = std::clamp(unclamped, lower[i], upper[i]);
    active[i] = (unclamped > lower[i] && unclamped < upper[i]) ? 1.0 : 0.0;
  }
}

int PrimalNewtonSolver::solve(Eigen::VectorXd& x, int max_iterations) {
  const int r = rows();
  int iteration = 0;
  for (; iteration < max_iterations; ++iteration) {
    // The gradient M x - J^T lambda and the Hessian M + J^T diag(D active) J at x.
    row_velocity_.noalias() = jacobian * x;
    row_impulses(row_velocity_, impulses_, active_);
    mass_x_.noalias() = mass * x;
    gradient_ = mass_x_;
    gradient_.noalias() -= jacobian.transpose() * impulses_;
    for (int i = 0; i < r; ++i)
      weighted_jacobian_.row(i) = (active_[i] * stiffness[i]) * jacobian.row(i);
    hessian_ = mass;
    hessian_.noalias() += jacobian.transpose() * weighted_jacobian_;
    factor_.compute(hessian_);
    if (factor_.info() != Eigen::Success) break;
    step_ = -factor_.solve(gradient_);
    // The exact line search: the root of the slope f'(x + a p), which increases with a
    // (piecewise linearly), by Newton's method on a kept inside a bracket.
    row_step_.noalias() = jacobian * step_;
    mass_step_.noalias() = mass * step_;
    const double curvature_mass = step_.dot(mass_step_);
    const double slope_mass = step_.dot(mass_x_);
    if (!(curvature_mass > 0)) break;
    double low = 0.0, high = std::numeric_limits<double>::infinity(), a = 1.0;
    for (int search = 0; search < 30; ++search) {
      trial_ = row_velocity_ + a * row_step_;
      row_impulses(trial_, trial_, trial_active_);  // trial_ now holds lambda at x + a p
      double slope = slope_mass + a * curvature_mass - row_step_.dot(trial_);
      double curvature = curvature_mass;
      for (int i = 0; i < r; ++i)
        curvature += trial_active_[i] * stiffness[i] * row_step_[i] * row_step_[i];
      if (std::abs(slope) <= 1e-12 * (std::abs(slope_mass) + curvature * std::abs(a) + 1e-300))
        break;
      if (slope < 0)
        low = a;
      else
        high = a;
      double next = a - slope / curvature;
      if (!(next > low && next < high)) next = std::isfinite(high) ? 0.5 * (low + high) : 2.0 * a;
      if (next == a) break;
      a = next;
    }
    x += a * step_;
    // Converged: the step (the Newton step of an unchanged active set is exact) is negligible.
    if (std::abs(a) * step_.norm() <= 1e-13 * (1.0 + x.norm())) {
      ++iteration;
      break;
    }
  }
  row_velocity_.noalias() = jacobian * x;
  row_impulses(row_velocity_, impulses_, active_);
  return iteration;
}

}  // namespace nsr::sim
