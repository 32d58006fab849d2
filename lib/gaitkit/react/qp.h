#pragma once
// The foot-placement QP of Sec. IV-F,
//   min 1/2 (x - x_ref)^T Q (x - x_ref)   s.t.  M x = N  [, lo <= x <= hi],
// with diagonal Q > 0 and a few equality rows (two: terminal COG position and velocity).
// Lagrangian 1/2 (x-r)^T Q (x-r) + lambda^T (M x - N) + mu_hi^T (x - hi) + mu_lo^T (lo - x).
#include <Eigen/Core>
#include <vector>

namespace gaitkit::react {

struct QpProblem {
  Eigen::VectorXd x_ref;  ///< reference placements
  Eigen::VectorXd q;      ///< diagonal of Q (> 0)
  Eigen::MatrixXd M;      ///< equality rows
  Eigen::VectorXd N;
  Eigen::VectorXd lo, hi;  ///< bounds (+-inf where none); empty: unbounded
};

enum class Active { None, Lower, Upper };

struct QpSolution {
  Eigen::VectorXd x;
  Eigen::VectorXd lambda;  ///< equality multipliers
  Eigen::VectorXd mu;      ///< bound multipliers (>= 0; on the active bound of each variable)
  std::vector<Active> active;
  int iterations = 0;
  double equality_residual = 0;  ///< max |M x - N|
};

/// (21) with Q^-1 (ERRATA E8), solved through a pivoted LDLT of M Q^-1 M^T (ERRATA E9).
/// Throws NumericalError when M Q^-1 M^T is singular (e.g. one free foot, ERRATA E7).
QpSolution solve_equality_qp(const QpProblem& p);
/// The same into `s`, reusing its storage (no allocation when the sizes are unchanged).
void solve_equality_qp(const QpProblem& p, QpSolution& s);

/// The exact box-constrained QP: semismooth Newton on the (concave, piecewise quadratic)
/// dual in lambda, x(lambda) = clip(x_ref - Q^-1 M^T lambda, lo, hi), with a line search.
/// Finite for this piecewise-linear system; equals solve_equality_qp when no bound is
/// active. Throws NumericalError "infeasible bounds" with a certificate (a direction d
/// with d.N outside the support of {M x : lo <= x <= hi}) or on non-convergence.
QpSolution solve_bounded_qp(const QpProblem& p);

/// Max violation of the KKT conditions of a solution: stationarity, primal feasibility,
/// multiplier signs and complementarity (for tests and reports).
double kkt_violation(const QpProblem& p, const QpSolution& s);

}  // namespace gaitkit::react
