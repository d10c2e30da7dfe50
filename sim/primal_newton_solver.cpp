#include "sim/primal_newton_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>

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
    weighted_jacobian_.resize(capacity, dofs);
    gradient_.resize(dofs);
    step_.resize(dofs);
    mass_x_.resize(dofs);
    mass_step_.resize(dofs);
    hessian_.resize(dofs, dofs);
    factor_ = Eigen::LLT<Eigen::MatrixXd>(dofs);
  }
  dofs_ = dofs;
  rows_ = rows;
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
  const int r = rows_;
  const auto J = jacobian.topRows(r);
  const auto weighted_J = weighted_jacobian_.topRows(r);
  auto y = row_velocity_.head(r);
  auto q = row_step_.head(r);
  const auto lambda = impulses_.head(r);
  int iteration = 0;
  for (; iteration < max_iterations; ++iteration) {
    // The gradient M x - J^T lambda and the Hessian M + J^T diag(D active) J at x.
    y.noalias() = J * x;
    row_impulses(row_velocity_, impulses_, active_);
    mass_x_.noalias() = mass * x;
    gradient_ = mass_x_;
    gradient_.noalias() -= J.transpose() * lambda;
    for (int i = 0; i < r; ++i)
      weighted_jacobian_.row(i) = (active_[i] * stiffness[i]) * jacobian.row(i);
    hessian_ = mass;
    hessian_.noalias() += J.transpose() * weighted_J;
    factor_.compute(hessian_);
    if (factor_.info() != Eigen::Success) break;
    step_ = gradient_;
    factor_.solveInPlace(step_);
    step_ = -step_;
    // The exact line search: the root of the slope f'(x + a p), which increases with a
    // (piecewise linearly), by Newton's method on a kept inside a bracket.
    q.noalias() = J * step_;
    mass_step_.noalias() = mass * step_;
    const double curvature_mass = step_.dot(mass_step_);
    const double slope_mass = step_.dot(mass_x_);
    if (!(curvature_mass > 0)) break;
    double low = 0.0, high = std::numeric_limits<double>::infinity(), a = 1.0;
    for (int search = 0; search < 30; ++search) {
      trial_.head(r) = y + a * q;
      row_impulses(trial_, trial_, trial_active_);  // trial_ now holds lambda at x + a p
      const double slope = slope_mass + a * curvature_mass - q.dot(trial_.head(r));
      double curvature = curvature_mass;
      for (int i = 0; i < r; ++i) curvature += trial_active_[i] * stiffness[i] * q[i] * q[i];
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
  y.noalias() = J * x;
  row_impulses(row_velocity_, impulses_, active_);
  return iteration;
}

}  // namespace nsr::sim
