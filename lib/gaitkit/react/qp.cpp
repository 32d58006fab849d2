#include "gaitkit/react/qp.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "gaitkit/io/error.h"

namespace gaitkit::react {

namespace {

bool has_bounds(const QpProblem& p) { return p.lo.size() > 0 || p.hi.size() > 0; }
double lo_of(const QpProblem& p, int i) { return p.lo.size() ? p.lo(i) : -std::numeric_limits<double>::infinity(); }
double hi_of(const QpProblem& p, int i) { return p.hi.size() ? p.hi(i) : std::numeric_limits<double>::infinity(); }

void check_shapes(const QpProblem& p) {
  const auto n = p.x_ref.size();
  if (p.q.size() != n || p.M.cols() != n || p.M.rows() != p.N.size() || (p.lo.size() && p.lo.size() != n) ||
      (p.hi.size() && p.hi.size() != n))
    throw std::invalid_argument("QP: inconsistent dimensions");
  for (int i = 0; i < n; ++i)
    if (!(p.q(i) > 0)) throw InputError("QP: weights must be positive");
}

[[noreturn]] void throw_singular(const char* what) {
  throw NumericalError(std::string(what) + ": M Q^-1 M^T is singular (at least two free steps are needed, ERRATA E7)");
}

// Solves S y = b for the small symmetric PSD S, throwing when it is singular.
Eigen::VectorXd solve_spd(const Eigen::MatrixXd& S, const Eigen::VectorXd& b, const char* what) {
  Eigen::FullPivLU<Eigen::MatrixXd> lu(S);
  const double scale = S.cwiseAbs().maxCoeff();
  lu.setThreshold(1e-13);
  if (!(scale > 0) || lu.rank() < S.rows()) throw_singular(what);
  return lu.solve(b);
}

// The 2 x 2 case in closed form, no allocation (S is well conditioned after the scaling of
// ERRATA E9).
Eigen::Vector2d solve_spd2(const Eigen::Matrix2d& S, const Eigen::Vector2d& b, const char* what) {
  const double scale = S.cwiseAbs().maxCoeff();
  const double det = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
  if (!(scale > 0) || !(std::abs(det) > 1e-13 * scale * scale)) throw_singular(what);
  return Eigen::Vector2d(S(1, 1) * b(0) - S(0, 1) * b(1), S(0, 0) * b(1) - S(1, 0) * b(0)) / det;
}

void fill_multipliers(const QpProblem& p, QpSolution& s) {
  const int n = int(p.x_ref.size());
  // gradient of the Lagrangian without the bound terms, g_i = q_i (x_i - r_i) + (M^T lambda)_i
  auto g = [&](int i) { return p.q(i) * (s.x(i) - p.x_ref(i)) + p.M.col(i).dot(s.lambda); };
  s.mu.setZero(n);
  s.active.assign(std::size_t(n), Active::None);
  for (int i = 0; i < n; ++i) {
    if (s.x(i) >= hi_of(p, i)) {
      s.active[std::size_t(i)] = Active::Upper;
      s.mu(i) = -g(i);
    } else if (s.x(i) <= lo_of(p, i)) {
      s.active[std::size_t(i)] = Active::Lower;
      s.mu(i) = g(i);
    }
  }
  s.equality_residual = 0;
  for (int k = 0; k < p.M.rows(); ++k)
    s.equality_residual = std::max(s.equality_residual, std::abs(p.M.row(k).dot(s.x) - p.N(k)));
}

}  // namespace

// (21), ERRATA E8: x = x_ref - Q^-1 M^T (M Q^-1 M^T)^-1 (M x_ref - N).
QpSolution solve_equality_qp(const QpProblem& p) {
  QpSolution s;
  solve_equality_qp(p, s);
  return s;
}

void solve_equality_qp(const QpProblem& p, QpSolution& s) {
  check_shapes(p);
  const int n = int(p.x_ref.size());
  if (p.M.rows() == 2) {  // the terminal rows of (19): fixed-size, allocation-free
    Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = -p.N.head<2>();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d m = p.M.col(i);  // fixed size: the outer product needs no temporary
      S.noalias() += m * m.transpose() / p.q(i);
      b += m * p.x_ref(i);
    }
    const Eigen::Vector2d lambda = solve_spd2(S, b, "foot-placement QP");
    s.lambda = lambda;
    s.x.resize(n);
    for (int i = 0; i < n; ++i) s.x(i) = p.x_ref(i) - p.M.col(i).dot(lambda) / p.q(i);
  } else {
    const Eigen::VectorXd qinv = p.q.cwiseInverse();
    const Eigen::MatrixXd MQi = p.M * qinv.asDiagonal();
    const Eigen::MatrixXd S = MQi * p.M.transpose();
    s.lambda = solve_spd(S, Eigen::VectorXd(p.M * p.x_ref - p.N), "foot-placement QP");
    s.x = p.x_ref - MQi.transpose() * s.lambda;
  }
  s.iterations = 1;
  fill_multipliers(p, s);
}

namespace {

// Exact feasibility of {M x = N, lo <= x <= hi} for two equality rows: N lies in the
// zonotope {M x} iff d.N <= h(d) for the normals d = +-perp(m_i) of its edges (h the
// support function). Returns a violating direction, or a zero vector when feasible.
Eigen::VectorXd infeasibility_direction(const QpProblem& p) {
  const int n = int(p.x_ref.size());
  if (p.M.rows() != 2) return Eigen::VectorXd::Zero(p.M.rows());
  const double scale = std::max(1.0, p.N.cwiseAbs().maxCoeff());
  for (int i = 0; i < n; ++i) {
    for (double sign : {1.0, -1.0}) {
      Eigen::Vector2d d(-p.M(1, i), p.M(0, i));
      if (d.norm() == 0) continue;
      d *= sign / d.norm();
      double h = 0;
      for (int k = 0; k < n; ++k) {
        const double c = d.dot(p.M.col(k));
        if (std::abs(c) <= 1e-15 * p.M.col(k).norm()) continue;
        h += c > 0 ? c * hi_of(p, k) : c * lo_of(p, k);
      }
      if (d.dot(p.N) > h + 1e-12 * scale) return d;
    }
  }
  return Eigen::VectorXd::Zero(2);
}

}  // namespace

namespace {

// With the active set found, re-solve the equality QP on the free variables with the
// others fixed at their bounds: the same precision as the unbounded solution (21).
QpSolution polish(const QpProblem& p, const Eigen::VectorXd& x, const Eigen::VectorXd& lam,
                  const Eigen::VectorXd& freemask) {
  QpSolution s;
  s.x = x;
  s.lambda = lam;
  std::vector<int> fr;
  for (int i = 0; i < int(x.size()); ++i)
    if (freemask(i) > 0) fr.push_back(i);
  if (int(fr.size()) >= p.M.rows()) {
    QpProblem sub;
    sub.M.resize(p.M.rows(), fr.size());
    sub.q.resize(fr.size());
    sub.x_ref.resize(fr.size());
    Eigen::VectorXd fixed = x;
    for (std::size_t k = 0; k < fr.size(); ++k) {
      sub.M.col(k) = p.M.col(fr[k]);
      sub.q(k) = p.q(fr[k]);
      sub.x_ref(k) = p.x_ref(fr[k]);
      fixed(fr[k]) = 0;
    }
    sub.N = p.N - p.M * fixed;
    try {
      const QpSolution e = solve_equality_qp(sub);
      Eigen::VectorXd x2 = x;
      bool ok = true;
      for (std::size_t k = 0; k < fr.size(); ++k) {
        x2(fr[k]) = e.x(k);
        ok = ok && e.x(k) >= lo_of(p, fr[k]) - 1e-12 && e.x(k) <= hi_of(p, fr[k]) + 1e-12;
      }
      if (ok) {
        s.x = x2;
        s.lambda = e.lambda;
      }
    } catch (const NumericalError&) {
      // keep the unpolished solution
    }
  }
  fill_multipliers(p, s);
  return s;
}

}  // namespace

QpSolution solve_bounded_qp(const QpProblem& p) {
  check_shapes(p);
  QpSolution eq = solve_equality_qp(p);
  const int n = int(p.x_ref.size()), k = int(p.N.size());
  if (!has_bounds(p)) return eq;
  bool inside = true;
  for (int i = 0; i < n; ++i) inside = inside && eq.x(i) >= lo_of(p, i) && eq.x(i) <= hi_of(p, i);
  if (inside) return eq;
  if (infeasibility_direction(p).norm() > 0)
    throw NumericalError("infeasible bounds: no foot placement within the bounds meets the terminal condition");

  // Dual ascent: theta(lambda) = min_{lo<=x<=hi} L(x, lambda) is concave and piecewise
  // quadratic with gradient F = M x(lambda) - N. Newton direction from the generalised
  // Hessian, then an exact line search over the breakpoints of the piecewise-linear
  // directional derivative; finite for this structure.
  const Eigen::VectorXd qinv = p.q.cwiseInverse();
  auto primal = [&](const Eigen::VectorXd& lam, Eigen::VectorXd& x, Eigen::VectorXd& freemask) {
    x = p.x_ref - qinv.cwiseProduct(p.M.transpose() * lam);
    freemask.setOnes(n);
    for (int i = 0; i < n; ++i) {
      if (x(i) > hi_of(p, i)) x(i) = hi_of(p, i), freemask(i) = 0;
      else if (x(i) < lo_of(p, i)) x(i) = lo_of(p, i), freemask(i) = 0;
    }
  };
  const double scale = std::max(1.0, p.N.cwiseAbs().maxCoeff() + (p.M * p.x_ref).cwiseAbs().maxCoeff());
  const double tol = 1e-12 * scale;
  const double hs = (p.M * qinv.asDiagonal() * p.M.transpose()).norm();
  Eigen::VectorXd lam = eq.lambda, x, mask;
  primal(lam, x, mask);
  for (int it = 1; it <= 500; ++it) {
    const Eigen::VectorXd F = p.M * x - p.N;
    if (F.cwiseAbs().maxCoeff() <= tol) {
      QpSolution s = polish(p, x, lam, mask);
      s.iterations = it;
      return s;
    }
    const Eigen::MatrixXd H = p.M * (mask.cwiseProduct(qinv)).asDiagonal() * p.M.transpose();
    Eigen::LDLT<Eigen::MatrixXd> ldlt(H + 1e-10 * hs * Eigen::MatrixXd::Identity(k, k));
    Eigen::VectorXd d = ldlt.solve(F);
    if (!d.allFinite() || F.dot(d) <= 0) d = F;
    // phi'(s) = d.(M x(lambda + s d) - N), x_i(s) = clip(a_i - b_i s): piecewise linear,
    // non-increasing; find its root.
    const Eigen::VectorXd a = p.x_ref - qinv.cwiseProduct(p.M.transpose() * lam);
    const Eigen::VectorXd b = qinv.cwiseProduct(p.M.transpose() * d);
    const Eigen::VectorXd c = p.M.transpose() * d;  // d.m_i
    std::vector<double> br;
    for (int i = 0; i < n; ++i) {
      if (b(i) == 0) continue;
      for (double bound : {lo_of(p, i), hi_of(p, i)}) {
        if (!std::isfinite(bound)) continue;
        const double si = (a(i) - bound) / b(i);
        if (si > 0) br.push_back(si);
      }
    }
    std::sort(br.begin(), br.end());
    auto dphi = [&](double s) {
      double v = -d.dot(p.N);
      for (int i = 0; i < n; ++i) v += c(i) * std::clamp(a(i) - b(i) * s, lo_of(p, i), hi_of(p, i));
      return v;
    };
    double s0 = 0, g0 = dphi(0), step = -1;
    for (double s1 : br) {
      const double g1 = dphi(s1);
      if (g1 <= 0) {
        step = g0 == g1 ? s0 : s0 + (s1 - s0) * g0 / (g0 - g1);
        break;
      }
      s0 = s1;
      g0 = g1;
    }
    if (step < 0) {  // beyond the last breakpoint phi' is linear
      const double g1 = dphi(s0 + 1.0);
      if (!(g1 < g0))
        throw NumericalError("infeasible bounds: no foot placement within the bounds meets the terminal condition");
      step = s0 + g0 / (g0 - g1);
    }
    lam += step * d;
    primal(lam, x, mask);
  }
  throw NumericalError("bounded foot-placement QP did not converge in 500 iterations");
}

double kkt_violation(const QpProblem& p, const QpSolution& s) {
  const int n = int(p.x_ref.size());
  Eigen::VectorXd g = p.q.cwiseProduct(s.x - p.x_ref) + p.M.transpose() * s.lambda;
  double v = (p.M * s.x - p.N).cwiseAbs().maxCoeff();
  for (int i = 0; i < n; ++i) {
    double r = g(i);
    if (s.active[i] == Active::Upper) r += s.mu(i), v = std::max(v, std::abs(s.x(i) - hi_of(p, i)));
    if (s.active[i] == Active::Lower) r -= s.mu(i), v = std::max(v, std::abs(s.x(i) - lo_of(p, i)));
    v = std::max({v, std::abs(r), -s.mu(i)});
    v = std::max({v, s.x(i) - hi_of(p, i), lo_of(p, i) - s.x(i)});
  }
  return v;
}

}  // namespace gaitkit::react
