#include "gaitkit/plan/plan.h"

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>

#include "gaitkit/io/error.h"

namespace gaitkit::plan {

Plan::Plan(std::vector<Segment> segments, double gravity, StartPhase start)
    : segments_(std::move(segments)), gravity_(gravity), start_(start) {}

std::size_t Plan::segment_at(double t) const {
  // upper_bound on start times: the last segment starting at or before t.
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                             [](double tt, const Segment& s) { return tt < s.t_start; });
  if (it == segments_.begin()) return 0;
  return std::size_t(it - segments_.begin()) - 1;
}

PlanState Plan::at(double t) const {
  PlanState st;
  st.t = t;
  st.segment = segment_at(t);
  const Segment& s = segments_[st.segment];
  const double tau = t - s.t_start;
  st.phase = s.spec.phase;
  for (int a = 0; a < 2; ++a) st.axis[a] = s.axis[a].at(tau);
  st.com_z = s.spec.com_z_start + (s.spec.com_z_end - s.spec.com_z_start) * (tau / s.spec.duration);
  return st;
}

ComState initial_com(const Footsteps& f, const std::vector<SegmentSpec>& specs) {
  if (f.start_com) return *f.start_com;
  ComState x0;
  for (int a = 0; a < 2; ++a) x0[a] = {specs.front().zmp_start(a), 0.0};
  return x0;
}

// (14): the terminal state of each segment is the initial state of the next.
Plan propagate(const std::vector<SegmentSpec>& specs, double t0, const ComState& x0, double gravity,
               StartPhase start) {
  std::vector<Segment> segs;
  segs.reserve(specs.size());
  ComState X = x0;
  double t = t0;
  for (const SegmentSpec& sp : specs) {
    Segment s{sp, t, {}};
    for (int a = 0; a < 2; ++a) {
      s.axis[a] = lipm::AxisSegment::from_initial_state(sp.zmp[a], sp.omega, sp.duration, X[a](0), X[a](1));
      const lipm::AxisState e = s.axis[a].at(sp.duration);
      X[a] = {e.x, e.v};
    }
    t += sp.duration;
    segs.push_back(std::move(s));
  }
  return Plan(std::move(segs), gravity, start);
}

Plan solve_rest_to_rest(std::vector<SegmentSpec> specs, double t0, const ComState& x0,
                        const Eigen::Vector2d& x_final, double gravity, StartPhase start) {
  const int m = int(specs.size());
  if (m < 2) throw NumericalError("rest-to-rest problem needs at least two segments");
  // Unknowns: alpha_j, beta_j (j = 0..m-1) of x_j = q_j + alpha e^{w(tau-T)} + beta e^{-w tau},
  // then c_first, c_last (bump coefficients). Rows: initial x, xdot/w; continuity of x and
  // xdot/w at each inner bound; terminal x, xdot/w. The velocity rows are divided by the
  // omega of the segment they come from, so every coefficient is O(1).
  const int n = 2 * m + 2, ic0 = 2 * m, ic1 = 2 * m + 1;
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(8 * m + 8);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, 2);

  std::vector<double> decay(m);
  std::vector<lipm::Poly> bump_q(m);  // particular solution of the bump, first and last only
  for (int j = 0; j < m; ++j) decay[j] = std::exp(-specs[j].omega * specs[j].duration);
  auto bump_col = [&](int j) { return j == 0 ? ic0 : (j == m - 1 ? ic1 : -1); };
  for (int j : {0, m - 1}) bump_q[j] = lipm::lipm_particular(lipm::quartic_bump(specs[j].duration), specs[j].omega);

  // Adds sign * [x; xdot/scale] of segment j at local time `at_start ? 0 : T` to rows r, r+1,
  // and moves the known polynomial part to the right-hand side.
  auto add_state = [&](int r, int j, bool at_start, double sign, double scale) {
    const SegmentSpec& s = specs[j];
    const double w = s.omega, T = s.duration, tau = at_start ? 0.0 : T;
    const double eu = at_start ? decay[j] : 1.0, es = at_start ? 1.0 : decay[j];
    trip.emplace_back(r, 2 * j, sign * eu);
    trip.emplace_back(r, 2 * j + 1, sign * es);
    trip.emplace_back(r + 1, 2 * j, sign * w * eu / scale);
    trip.emplace_back(r + 1, 2 * j + 1, -sign * w * es / scale);
    for (int a = 0; a < 2; ++a) {
      const lipm::Poly q = lipm::lipm_particular(s.zmp[a], w);
      rhs(r, a) -= sign * q(tau);
      rhs(r + 1, a) -= sign * q.d1(tau) / scale;
    }
    if (int c = bump_col(j); c >= 0) {
      trip.emplace_back(r, c, sign * bump_q[j](tau));
      trip.emplace_back(r + 1, c, sign * bump_q[j].d1(tau) / scale);
    }
  };

  int r = 0;
  add_state(r, 0, true, 1.0, specs[0].omega);
  for (int a = 0; a < 2; ++a) {
    rhs(r, a) += x0[a](0);
    rhs(r + 1, a) += x0[a](1) / specs[0].omega;
  }
  r += 2;
  for (int j = 0; j + 1 < m; ++j, r += 2) {
    add_state(r, j, false, 1.0, specs[j].omega);
    add_state(r, j + 1, true, -1.0, specs[j].omega);
  }
  add_state(r, m - 1, false, 1.0, specs[m - 1].omega);
  for (int a = 0; a < 2; ++a) rhs(r, a) += x_final(a);  // at rest: x = x_final, xdot = 0

  Eigen::SparseMatrix<double> K(n, n);
  K.setFromTriplets(trip.begin(), trip.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(K);
  if (lu.info() != Eigen::Success) throw NumericalError("rest-to-rest boundary-value problem is singular");
  Eigen::MatrixXd sol = lu.solve(rhs);
  sol += lu.solve(rhs - K * sol);  // one step of iterative refinement
  if (lu.info() != Eigen::Success || !sol.allFinite())
    throw NumericalError("rest-to-rest boundary-value problem could not be solved");

  std::vector<Segment> segs;
  segs.reserve(m);
  double t = t0;
  for (int j = 0; j < m; ++j) {
    Segment s{specs[j], t, {}};
    for (int a = 0; a < 2; ++a) {
      if (int c = bump_col(j); c >= 0)
        s.spec.zmp[a] = s.spec.zmp[a] + lipm::quartic_bump(specs[j].duration) * sol(c, a);
      s.axis[a] = lipm::AxisSegment(s.spec.zmp[a], s.spec.omega, s.spec.duration, sol(2 * j, a), sol(2 * j + 1, a));
    }
    t += specs[j].duration;
    segs.push_back(std::move(s));
  }
  return Plan(std::move(segs), gravity, start);
}

Plan plan_analytic(const Footsteps& f) {
  std::vector<SegmentSpec> specs = layout(f);
  if (f.phase == StartPhase::Rest) {
    ComState x0;
    for (int a = 0; a < 2; ++a) x0[a] = {specs.front().zmp_start(a), 0.0};
    const Eigen::Vector2d xf = specs.back().zmp_end.head<2>();
    return solve_rest_to_rest(std::move(specs), 0.0, x0, xf, f.gravity, f.phase);
  }
  return propagate(specs, 0.0, initial_com(f, specs), f.gravity, f.phase);
}

}  // namespace gaitkit::plan
