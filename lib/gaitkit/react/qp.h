#pragma once
// The foot-placement QP of Sec. IV-F,
//   min 1/2 (x - x_ref)^T Q (x - x_ref)   s.t.  M x = N  [, lo <= x <= hi] [, g_lo <= G x <= g_hi],
// with diagonal Q > 0 and a few equality rows (two per axis: terminal COG position and
// velocity); the rows G are the kinematic step limits (step_limits.h).
// Lagrangian 1/2 (x-r)^T Q (x-r) + lambda^T (M x - N) + mu_hi^T (x - hi) + mu_lo^T (lo - x)
//   + nu_hi^T (G x - g_hi) + nu_lo^T (g_lo - G x).
#include <Eigen/Core>
#include <vector>

namespace gaitkit::react {

struct QpProblem {
  Eigen::VectorXd x_ref;  ///< reference placements
  Eigen::VectorXd q;      ///< diagonal of Q (> 0)
  Eigen::MatrixXd M;      ///< equality rows
  Eigen::VectorXd N;
  Eigen::VectorXd lo, hi;  ///< bounds (+-inf where none); empty: unbounded
  Eigen::MatrixXd G;       ///< inequality rows (0 rows: none)
  Eigen::VectorXd g_lo, g_hi;  ///< g_lo <= G x <= g_hi (+-inf where none)
};

enum class Active { None, Lower, Upper };

struct QpSolution {
  Eigen::VectorXd x;
  Eigen::VectorXd lambda;  ///< equality multipliers
  Eigen::VectorXd mu;      ///< bound multipliers (>= 0; on the active bound of each variable)
  std::vector<Active> active;
  Eigen::VectorXd row_mu;            ///< inequality-row multipliers (>= 0, on the active side of each row)
  std::vector<Active> row_active;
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

/// The dual active-set method of Goldfarb and Idnani (1983) for the general problem (bounds
/// and rows G), in the variables u = Q^{1/2} (x - x_ref) where the Hessian is the identity:
/// from the minimum-norm point of the equalities, the most violated inequality is added
/// until none is, dropping an active one whose multiplier would turn negative; the active
/// normals are kept orthonormalised (Gram-Schmidt, twice), so each step is exact. Finite.
/// Throws NumericalError "infeasible step constraints" when no x satisfies them all, and
/// the singular-QP error of solve_equality_qp for dependent equality rows. `ws` is scratch
/// storage: repeated solves of one shape allocate nothing.
struct QpWorkspace {
  Eigen::MatrixXd C, Qb, Rb;  ///< constraint normals (u space), orthonormal basis, triangular factor
  Eigen::VectorXd dinv, beta, cn, u, z, w, r, mu;
  std::vector<int> active;    ///< indices into the columns of C
  std::vector<int> kind;      ///< per column (qp.cpp: equality, bound, row; lower or upper or fixed)
  std::vector<int> index;     ///< per column: the equality, variable or row it comes from
  std::vector<char> in_active;
};
void solve_qp(const QpProblem& p, QpWorkspace& ws, QpSolution& s);
QpSolution solve_qp(const QpProblem& p);

/// Max violation of the KKT conditions of a solution: stationarity, primal feasibility,
/// multiplier signs and complementarity (for tests and reports).
double kkt_violation(const QpProblem& p, const QpSolution& s);

}  // namespace gaitkit::react
