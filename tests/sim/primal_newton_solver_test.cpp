// MuJoCo's Newton solver for soft rows (sim/primal_newton_solver): its minimiser satisfies every
// row's law and the momentum balance, and equals what sequential impulses reach after many sweeps.

#include "sim/primal_newton_solver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace nsr::sim {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// A random problem: n dofs, r rows (a third bilateral, the rest unilateral impulses >= 0, one
// bounded on both sides), with M symmetric positive definite.
PrimalNewtonSolver random_problem(int n, int r, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  PrimalNewtonSolver problem;
  problem.resize(n, r);
  Eigen::MatrixXd B(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) B(i, j) = normal(rng);
  problem.mass = B * B.transpose() + n * Eigen::MatrixXd::Identity(n, n);
  for (int i = 0; i < r; ++i) {
    for (int j = 0; j < n; ++j) problem.jacobian(i, j) = normal(rng);
    problem.target[i] = normal(rng);
    problem.stiffness[i] = std::exp(2.0 * normal(rng));  // stiff and soft rows
    problem.lower[i] = i % 3 == 0 ? -kInfinity : 0.0;
    problem.upper[i] = i == 1 ? 0.3 : kInfinity;
  }
  return problem;
}

// The optimality conditions: lambda = clamp(D (b - J x)) and M x = J^T lambda.
void expect_optimal(const PrimalNewtonSolver& p, const Eigen::VectorXd& x, double tolerance) {
  const Eigen::VectorXd y = p.jacobian * x;
  for (int i = 0; i < p.rows(); ++i) {
    const double lambda = std::clamp(p.stiffness[i] * (p.target[i] - y[i]), p.lower[i], p.upper[i]);
    EXPECT_NEAR(p.impulses()[i], lambda, tolerance) << "row " << i;
  }
  const Eigen::VectorXd balance = p.mass * x - p.jacobian.transpose() * p.impulses();
  EXPECT_LT(balance.norm(), tolerance * (1.0 + (p.mass * x).norm()));
}

TEST(PrimalNewtonSolver, BilateralRowsAreOneLinearSolve) {
  // Without bounds the cost is quadratic: (M + J^T D J) x = J^T D b, reached in one step.
  PrimalNewtonSolver problem = random_problem(7, 5, 1);
  problem.lower.setConstant(-kInfinity);
  problem.upper.setConstant(kInfinity);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(7);
  const int iterations = problem.solve(x);
  const Eigen::MatrixXd H = problem.mass + problem.jacobian.transpose() *
                                               problem.stiffness.asDiagonal() * problem.jacobian;
  const Eigen::VectorXd want = H.ldlt().solve(problem.jacobian.transpose() *
                                              problem.stiffness.asDiagonal() * problem.target);
  EXPECT_LT((x - want).norm(), 1e-12 * want.norm());
  EXPECT_LE(iterations, 2);
}

TEST(PrimalNewtonSolver, MinimiserSatisfiesEveryRowAndTheBalance) {
  for (unsigned seed = 0; seed < 20; ++seed) {
    PrimalNewtonSolver problem = random_problem(19, 40, seed);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(19);
    const int iterations = problem.solve(x, 50);
    EXPECT_LT(iterations, 50) << "seed " << seed;
    expect_optimal(problem, x, 1e-9);
    // A unilateral row pulls nowhere, and the bounded one stays within its bound.
    for (int i = 0; i < problem.rows(); ++i) {
      EXPECT_GE(problem.impulses()[i], problem.lower[i]);
      EXPECT_LE(problem.impulses()[i], problem.upper[i]);
    }
  }
}

TEST(PrimalNewtonSolver, AgreesWithConvergedSequentialImpulses) {
  // Projected Gauss-Seidel on the same rows, (A + R) lambda = b - J x_free with A = J M^-1 J^T,
  // swept until it stops changing: the impulses and velocities Newton's method finds.
  PrimalNewtonSolver problem = random_problem(10, 12, 7);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(10);
  problem.solve(x);
  const Eigen::MatrixXd inverse_mass = problem.mass.inverse();
  Eigen::VectorXd lambda = Eigen::VectorXd::Zero(12), v = Eigen::VectorXd::Zero(10);
  for (int sweep = 0; sweep < 20000; ++sweep)
    for (int i = 0; i < 12; ++i) {
      const Eigen::VectorXd response = inverse_mass * problem.jacobian.row(i).transpose();
      const double A = problem.jacobian.row(i).dot(response);
      const double R = 1.0 / problem.stiffness[i];
      const double delta =
          (problem.target[i] - problem.jacobian.row(i).dot(v) - R * lambda[i]) / (A + R);
      const double next = std::clamp(lambda[i] + delta, problem.lower[i], problem.upper[i]);
      v += response * (next - lambda[i]);
      lambda[i] = next;
    }
  EXPECT_LT((v - x).norm(), 1e-8 * (1.0 + x.norm()));
  EXPECT_LT((lambda - problem.impulses()).norm(), 1e-8 * (1.0 + lambda.norm()));
}

TEST(PrimalNewtonSolver, BodiesCoupledByFewRowsAreSolvedExactly) {
  // As a robot and a free cube: M block diagonal (dofs 0-12 and 13-18, the cube's linear dofs
  // diagonal), most rows on one block, two rows coupling both. The Hessian's envelope then skips
  // the zero blocks; the minimiser still satisfies every row and the balance.
  for (unsigned seed = 0; seed < 10; ++seed) {
    PrimalNewtonSolver problem = random_problem(19, 30, 100 + seed);
    problem.mass.block(0, 13, 13, 6).setZero();
    problem.mass.block(13, 0, 6, 13).setZero();
    problem.mass.block(13, 13, 3, 3) = 2.0 * Eigen::Matrix3d::Identity();
    problem.mass.block(13, 16, 3, 3).setZero();
    problem.mass.block(16, 13, 3, 3).setZero();
    for (int i = 0; i < problem.rows(); ++i) {
      if (i < 2) continue;  // the coupling rows
      if (i % 2 == 0)
        problem.jacobian.block(i, 13, 1, 6).setZero();  // a robot row
      else
        problem.jacobian.block(i, 0, 1, 13).setZero();  // a cube row
    }
    Eigen::VectorXd x = Eigen::VectorXd::Zero(19);
    EXPECT_LT(problem.solve(x, 50), 50) << "seed " << seed;
    expect_optimal(problem, x, 1e-9);
    // Without the coupling rows the two blocks are independent: each solves alone.
    problem.jacobian.topRows(2).setZero();
    Eigen::VectorXd apart = Eigen::VectorXd::Zero(19);
    problem.solve(apart, 50);
    expect_optimal(problem, apart, 1e-9);
  }
}

TEST(PrimalNewtonSolver, StartsFromAWarmStart) {
  // From the minimiser it stays there, in one iteration.
  PrimalNewtonSolver problem = random_problem(12, 20, 3);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(12);
  problem.solve(x);
  Eigen::VectorXd again = x;
  EXPECT_LE(problem.solve(again), 1);
  EXPECT_LT((again - x).norm(), 1e-12 * (1.0 + x.norm()));
}

TEST(PrimalNewtonSolver, FewerRowsAfterMoreReuseTheStorage) {
  // As from one substep to the next: a problem of 40 rows, then one of 9 in the same solver,
  // solved as by a fresh one (the rows beyond the 9 are not read).
  PrimalNewtonSolver reused = random_problem(8, 40, 11);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(8);
  reused.solve(x);
  const PrimalNewtonSolver small = random_problem(8, 9, 12);
  reused.resize(8, 9);
  reused.mass = small.mass;
  reused.jacobian.topRows(9) = small.jacobian;
  reused.target.head(9) = small.target;
  reused.stiffness.head(9) = small.stiffness;
  reused.lower.head(9) = small.lower;
  reused.upper.head(9) = small.upper;
  PrimalNewtonSolver fresh = small;
  Eigen::VectorXd x_reused = Eigen::VectorXd::Zero(8), x_fresh = Eigen::VectorXd::Zero(8);
  reused.solve(x_reused);
  fresh.solve(x_fresh);
  EXPECT_EQ(reused.rows(), 9);
  EXPECT_LT((x_reused - x_fresh).norm(), 1e-14 * (1.0 + x_fresh.norm()));
  EXPECT_LT((reused.impulses().head(9) - fresh.impulses().head(9)).norm(), 1e-12);
}

}  // namespace
}  // namespace nsr::sim
