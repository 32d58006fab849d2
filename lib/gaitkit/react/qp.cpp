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
  const int n = int(p.x_ref.size()), mg = int(p.G.rows());
  Eigen::VectorXd g = p.q.cwiseProduct(s.x - p.x_ref) + p.M.transpose() * s.lambda;
  double v = (p.M * s.x - p.N).cwiseAbs().maxCoeff();
  for (int j = 0; j < mg; ++j) {
    const double gx = p.G.row(j).dot(s.x);
    v = std::max({v, gx - p.g_hi(j), p.g_lo(j) - gx});
    if (s.row_active.empty() || s.row_active[std::size_t(j)] == Active::None) continue;
    const bool upper = s.row_active[std::size_t(j)] == Active::Upper;
    g += (upper ? 1.0 : -1.0) * s.row_mu(j) * p.G.row(j).transpose();
    v = std::max({v, std::abs(gx - (upper ? p.g_hi(j) : p.g_lo(j))), -s.row_mu(j)});
  }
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

namespace gaitkit::react {

namespace {

// The columns of the dual active-set method: a.x >= b, or a.x = b for the fixed kinds.
enum ColumnKind : int { kEquality, kBoundLower, kBoundUpper, kBoundFixed, kRowLower, kRowUpper, kRowFixed };
bool is_fixed(int k) { return k == kEquality || k == kBoundFixed || k == kRowFixed; }

// Appends column `col` of C to the orthonormal basis of the first k active columns (classical
// Gram-Schmidt, twice); false when it depends on them.
bool extend_basis(QpWorkspace& w, int k, int col) {
  const auto c = w.C.col(col);
  auto q = w.Qb.col(k);
  q = c;
  auto rk = w.Rb.col(k);
  rk.setZero();
  for (int pass = 0; pass < 2; ++pass)
    for (int j = 0; j < k; ++j) {
      const double h = w.Qb.col(j).dot(q);
      rk(j) += h;
      q -= h * w.Qb.col(j);
    }
  const double nrm = q.norm();
  if (!(nrm > 1e-12 * w.cn(col))) return false;
  q /= nrm;
  rk(k) = nrm;
  return true;
}

void rebuild_basis(QpWorkspace& w) {
  for (std::size_t j = 0; j < w.active.size(); ++j) extend_basis(w, int(j), w.active[j]);
}

// R y = b for the leading k x k upper-triangular block, in place.
void back_substitute(const QpWorkspace& w, int k, Eigen::VectorXd& y) {
  for (int i = k - 1; i >= 0; --i) {
    double v = y(i);
    for (int j = i + 1; j < k; ++j) v -= w.Rb(i, j) * y(j);
    y(i) = v / w.Rb(i, i);
  }
}

void drop_active(QpWorkspace& w, int l) {
  const int k = int(w.active.size());
  w.in_active[std::size_t(w.active[std::size_t(l)])] = 0;
  for (int j = l; j + 1 < k; ++j) w.mu(j) = w.mu(j + 1);
  w.active.erase(w.active.begin() + l);
  rebuild_basis(w);
}

// Column m: sign a . x >= sign b (a any vector expression; no temporary).
template <class A>
void add_column(QpWorkspace& w, int& m, int kind, int index, const A& a, double sign, double b,
                const Eigen::VectorXd& x_ref) {
  w.C.col(m) = sign * a.cwiseProduct(w.dinv);
  w.beta(m) = sign * (b - a.dot(x_ref));
  w.cn(m) = w.C.col(m).norm();
  w.kind[std::size_t(m)] = kind;
  w.index[std::size_t(m)] = index;
  ++m;
}

// The columns of lo <= a.x <= hi: one fixed column when lo == hi, else one per finite side.
int two_sided_columns(double lo, double hi) { return lo == hi ? 1 : int(std::isfinite(lo)) + int(std::isfinite(hi)); }

// Those columns, of kinds lower = base, upper = base + 1, fixed = base + 2 (a bound or a row).
template <class A>
void add_two_sided(QpWorkspace& w, int& m, int base, int index, const A& a, double lo, double hi,
                   const Eigen::VectorXd& x_ref) {
  static_assert(kBoundUpper == kBoundLower + 1 && kBoundFixed == kBoundLower + 2 && kRowUpper == kRowLower + 1 &&
                kRowFixed == kRowLower + 2);
  if (lo == hi) {
    add_column(w, m, base + 2, index, a, 1.0, lo, x_ref);
    return;
  }
  if (std::isfinite(lo)) add_column(w, m, base, index, a, 1.0, lo, x_ref);
  if (std::isfinite(hi)) add_column(w, m, base + 1, index, a, -1.0, hi, x_ref);
}

}  // namespace

QpSolution solve_qp(const QpProblem& p) {
  QpWorkspace w;
  QpSolution s;
  solve_qp(p, w, s);
  return s;
}

void solve_qp(const QpProblem& p, QpWorkspace& w, QpSolution& s) {
  check_shapes(p);
  const int n = int(p.x_ref.size()), me = int(p.M.rows()), mg = int(p.G.rows());
  if ((mg > 0 && p.G.cols() != n) || p.g_lo.size() != mg || p.g_hi.size() != mg)
    throw std::invalid_argument("QP: inconsistent inequality rows");
  // a.x >= b in x becomes c.u >= beta in u = Q^{1/2} (x - x_ref): c = Q^{-1/2} a, beta = b - a.x_ref
  int m = me;
  for (int i = 0; i < n; ++i) m += two_sided_columns(lo_of(p, i), hi_of(p, i));
  for (int j = 0; j < mg; ++j) m += two_sided_columns(p.g_lo(j), p.g_hi(j));
  w.dinv = p.q.cwiseSqrt().cwiseInverse();
  w.C.resize(n, m);
  w.beta.resize(m);
  w.cn.resize(m);
  w.kind.resize(std::size_t(m));
  w.index.resize(std::size_t(m));
  w.in_active.assign(std::size_t(m), 0);
  int col = 0;
  for (int k = 0; k < me; ++k) add_column(w, col, kEquality, k, p.M.row(k).transpose(), 1.0, p.N(k), p.x_ref);
  w.z.setZero(n);  // e_i
  for (int i = 0; i < n; ++i) {
    w.z(i) = 1;
    add_two_sided(w, col, kBoundLower, i, w.z, lo_of(p, i), hi_of(p, i), p.x_ref);
    w.z(i) = 0;
  }
  for (int j = 0; j < mg; ++j) add_two_sided(w, col, kRowLower, j, p.G.row(j).transpose(), p.g_lo(j), p.g_hi(j), p.x_ref);
  w.Qb.resize(n, n);
  w.Rb.resize(n, n);
  w.u.setZero(n);
  w.w.resize(n);
  w.r.resize(n);
  w.mu.setZero(n);
  w.active.clear();
  w.active.reserve(std::size_t(n));
  // The fixed columns first: u is the minimum-norm point of c_i.u = beta_i (u = Q y with
  // R^T y = beta_A), their multipliers from R mu = y.
  for (int c = 0; c < m; ++c) {
    if (!is_fixed(w.kind[std::size_t(c)])) continue;
    const int k = int(w.active.size());
    if (k >= n || !extend_basis(w, k, c)) {
      if (w.kind[std::size_t(c)] == kEquality) throw_singular("foot-placement QP");
      // a fixed variable or row that depends on the other fixed ones: consistent, or no solution
      w.r.head(k).noalias() = w.Qb.leftCols(k).transpose() * w.C.col(c);
      back_substitute(w, k, w.r);
      if (std::abs(w.r.head(k).dot(w.beta(w.active)) - w.beta(c)) > 1e-9 * (1 + std::abs(w.beta(c))))
        throw NumericalError("infeasible step constraints: the fixed steps and rows contradict each other");
      continue;
    }
    w.active.push_back(c);
    w.in_active[std::size_t(c)] = 1;
  }
  {
    const int k = int(w.active.size());
    for (int i = 0; i < k; ++i) {  // forward substitution R^T y = beta_A
      double v = w.beta(w.active[std::size_t(i)]);
      for (int j = 0; j < i; ++j) v -= w.Rb(j, i) * w.w(j);
      w.w(i) = v / w.Rb(i, i);
    }
    w.u.noalias() = w.Qb.leftCols(k) * w.w.head(k);
    w.mu.head(k) = w.w.head(k);
    back_substitute(w, k, w.mu);
  }
  const int max_iterations = 10 * (m + n) + 100;
  int it = 0;
  for (; it < max_iterations; ++it) {
    // the most violated inequality (distance in u space)
    int pc = -1;
    double worst = 0;
    const double un = w.u.norm();
    for (int c = 0; c < m; ++c) {
      if (w.in_active[std::size_t(c)] || is_fixed(w.kind[std::size_t(c)])) continue;
      const double sv = w.C.col(c).dot(w.u) - w.beta(c);
      const double tol = 1e-12 * (w.cn(c) * un + std::abs(w.beta(c))) + 1e-15 * w.cn(c);
      if (sv < -tol && sv / w.cn(c) < worst) worst = sv / w.cn(c), pc = c;
    }
    if (pc < 0) break;
    double mu_p = 0;
    for (;;) {
      const int k = int(w.active.size());
      const auto cp = w.C.col(pc);
      // z: c_p projected on the null space of the active normals; r: its coefficients on them
      w.w.head(k).noalias() = w.Qb.leftCols(k).transpose() * cp;
      w.z = cp;
      w.z.noalias() -= w.Qb.leftCols(k) * w.w.head(k);
      w.r.head(k).noalias() = w.Qb.leftCols(k).transpose() * w.z;
      w.z.noalias() -= w.Qb.leftCols(k) * w.r.head(k);
      w.r.head(k) += w.w.head(k);
      back_substitute(w, k, w.r);
      const double zc = w.z.dot(cp);
      const double t2 = w.z.norm() > 1e-12 * w.cn(pc) ? -(cp.dot(w.u) - w.beta(pc)) / zc : INFINITY;
      double t1 = INFINITY;
      int l = -1;
      for (int j = 0; j < k; ++j)
        if (!is_fixed(w.kind[std::size_t(w.active[std::size_t(j)])]) && w.r(j) > 0 && w.mu(j) / w.r(j) < t1)
          t1 = w.mu(j) / w.r(j), l = j;
      if (!std::isfinite(t1) && !std::isfinite(t2))
        throw NumericalError(
            "infeasible step constraints: no foot placement within the kinematic limits and bounds meets the terminal "
            "condition");
      const double t = std::min(t1, t2);
      if (std::isfinite(t2)) w.u += t * w.z;
      w.mu.head(k) -= t * w.r.head(k);
      mu_p += t;
      if (t2 <= t1) {  // full step: p joins the active set
        extend_basis(w, k, pc);
        w.active.push_back(pc);
        w.in_active[std::size_t(pc)] = 1;
        w.mu(k) = mu_p;
        break;
      }
      drop_active(w, l);  // partial step: l leaves, p is tried again
      if (++it >= max_iterations) break;
    }
  }
  if (it >= max_iterations) throw NumericalError("foot-placement QP with step constraints did not converge");
  // back to x and the multipliers of qp.h's Lagrangian (Q (x - r) = sum mu_i a_i)
  s.x = p.x_ref + w.dinv.cwiseProduct(w.u);
  s.lambda.setZero(me);
  s.mu.setZero(n);
  s.active.assign(std::size_t(n), Active::None);
  s.row_mu.setZero(mg);
  s.row_active.assign(std::size_t(mg), Active::None);
  for (std::size_t j = 0; j < w.active.size(); ++j) {
    const int c = w.active[j], i = w.index[std::size_t(c)];
    const double v = w.mu(Eigen::Index(j));
    switch (w.kind[std::size_t(c)]) {
      case kEquality: s.lambda(i) = -v; break;
      case kBoundLower: s.active[std::size_t(i)] = Active::Lower, s.mu(i) = v; break;
      case kBoundUpper: s.active[std::size_t(i)] = Active::Upper, s.mu(i) = v; break;
      case kBoundFixed: s.active[std::size_t(i)] = v >= 0 ? Active::Lower : Active::Upper, s.mu(i) = std::abs(v); break;
      case kRowLower: s.row_active[std::size_t(i)] = Active::Lower, s.row_mu(i) = v; break;
      case kRowUpper: s.row_active[std::size_t(i)] = Active::Upper, s.row_mu(i) = v; break;
      default: s.row_active[std::size_t(i)] = v >= 0 ? Active::Lower : Active::Upper, s.row_mu(i) = std::abs(v); break;
    }
  }
  s.iterations = it + 1;
  s.equality_residual = 0;
  for (int k = 0; k < me; ++k) s.equality_residual = std::max(s.equality_residual, std::abs(p.M.row(k).dot(s.x) - p.N(k)));
}

}  // namespace gaitkit::react
