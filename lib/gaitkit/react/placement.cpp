#include "gaitkit/react/placement.h"

#include <Eigen/SVD>

#include <cmath>


namespace gaitkit::react {

const char* to_string(Terminal t) { return t == Terminal::Foot ? "foot" : "zmp"; }

namespace {

// ERRATA E6: the free steps are those after the stance foot (single) or both feet (double).
int first_free_step(const plan::Footsteps& f) { return f.phase == plan::StartPhase::Double ? 2 : 1; }

}  // namespace

std::vector<int> free_steps(const plan::Footsteps& f) {
  std::vector<int> out;
  for (int k = first_free_step(f); k < int(f.steps.size()); ++k) out.push_back(k);
  return out;
}

namespace {

// The foot owning each ZMP boundary of the layout (-1: none): an SS segment on foot k
// starts at its ini point and ends at its end point; a DS onto foot k starts at the end
// point of foot k-1 (ERRATA E6, (15)-(16)).
void boundary_owners(const std::vector<plan::SegmentSpec>& segs, std::vector<int>& own) {
  own.assign(segs.size() + 1, -1);
  for (std::size_t j = 0; j < segs.size(); ++j) {
    const auto& s = segs[j];
    own[j] = s.phase == plan::Phase::SS ? s.step : s.step - 1;
    if (s.phase == plan::Phase::SS) own[j + 1] = s.step;
  }
}

// The weights (diagonal of Q): opt.weights, else "qp": {"weights"} of the walk, else 1.
// What is wrong with the weights `w` of n free steps (empty: nothing).
std::string weights_problem(const std::vector<double>& w, int n) {
  if (int(w.size()) != n)
    return "expected " + std::to_string(n) + " weights (one per free step), got " + std::to_string(w.size());
  for (double v : w)
    if (!(v > 0) || !std::isfinite(v)) return "weights must be positive numbers";
  return {};
}

void placement_weights(const plan::Footsteps& f, const PlacementOptions& opt, int n, std::vector<double>& w) {
  if (!opt.weights.empty()) {
    if (const std::string why = weights_problem(opt.weights, n); !why.empty()) throw WeightsError(why);
    w.assign(opt.weights.begin(), opt.weights.end());
  } else if (f.qp_weights) {
    if (const std::string why = weights_problem(*f.qp_weights, n); !why.empty())
      throw InputError(f.source + ": /qp/weights: " + why);
    w.assign(f.qp_weights->begin(), f.qp_weights->end());
  } else {
    w.assign(std::size_t(n), 1.0);
  }
}

// Bounds of the free steps on axis a (--max-deviation and per-step "bounds"); false when none.
bool placement_bounds(const plan::Footsteps& f, const PlacementOptions& opt, const std::vector<int>& free, int a,
                      QpProblem& prob) {
  const int n = int(free.size());
  auto bound_of = [&](int i) -> const auto& { return f.steps[std::size_t(free[std::size_t(i)])].bounds[std::size_t(a)]; };
  bool any = opt.max_deviation.has_value();
  for (int i = 0; i < n && !any; ++i) any = opt.use_document_bounds && bound_of(i);
  if (!any) return false;  // (no allocation on the unbounded path)
  prob.lo = Eigen::VectorXd::Constant(n, -INFINITY);
  prob.hi = Eigen::VectorXd::Constant(n, INFINITY);
  for (int i = 0; i < n; ++i) {
    if (opt.max_deviation) {
      prob.lo(i) = prob.x_ref(i) - *opt.max_deviation;
      prob.hi(i) = prob.x_ref(i) + *opt.max_deviation;
    }
    if (opt.use_document_bounds && bound_of(i)) {
      prob.lo(i) = std::max(prob.lo(i), (*bound_of(i))[0]);
      prob.hi(i) = std::min(prob.hi(i), (*bound_of(i))[1]);
    }
    if (prob.lo(i) > prob.hi(i))
      throw NumericalError("infeasible bounds on step " + std::to_string(free[std::size_t(i)]) + ": empty interval");
  }
  return true;
}

}  // namespace

Placement place_footsteps(const plan::Footsteps& f, const PlacementOptions& opt) {
  Replanner r;
  Placement out;
  r.place(f, opt, out);
  return out;
}

void Replanner::place(const plan::Footsteps& f, const PlacementOptions& opt, Placement& out) {
  if (f.phase == plan::StartPhase::Rest)
    io::fail(f.source, io::Json::json_pointer("/start/phase"),
             "foot placement needs a \"single\" or \"double\" start (the current state), got \"rest\"");
  const int first = first_free_step(f);
  const int n = int(f.steps.size()) - first;
  if (n < 2)
    throw NumericalError("foot-placement QP needs at least two free steps, got " + std::to_string(std::max(n, 0)) +
                         " (with one, M Q^-1 M^T is singular: ERRATA E7)");
  placement_weights(f, opt, n, weights_);

  plan::layout_into(f, segs_);
  boundary_owners(segs_, owner_);
  timing_.clear();
  for (const auto& s : segs_) timing_.push_back({s.omega, s.duration});
  lipm::chain_into(timing_, chain_, &chain_cache_);  // (14)
  const lipm::Chain& ch = chain_;
  const plan::ComState X1 = plan::initial_com(f, segs_);
  // ERRATA E9: split the terminal rows into the growing and the bounded part of the
  // propagation. The printed L = [[e^{-S}, e^{-S}/w], [1, -1/w]] is that split for one
  // omega; when omega changes along the window (com_z), the growth leaves the earlier
  // segments along a direction other than [1, w_last], and the "stable" row [1, -1/w_last]
  // keeps a multiple of e^S (cond(L M) up to 1e8, found by the property tests). The
  // growing direction is that of Ahat: L = [u1^T / sigma1; u2^T] with Ahat = U Sigma V^T
  // (for one omega, the printed L up to row scaling and O(e^{-2S})).
  const Eigen::JacobiSVD<Eigen::Matrix2d> svd(ch.A_hat, Eigen::ComputeFullU);
  Eigen::Matrix2d L;
  L.row(0) = svd.matrixU().col(0).transpose() / svd.singularValues()(0);
  L.row(1) = svd.matrixU().col(1).transpose();

  out.free_steps.resize(std::size_t(n));
  column_.assign(f.steps.size(), -1);
  for (int i = 0; i < n; ++i) {
    out.free_steps[std::size_t(i)] = first + i;
    column_[std::size_t(first + i)] = i;
  }
  out.terminal = opt.terminal;
  out.result = f;

  const std::size_t nb = segs_.size() + 1;  // boundaries
  // the column of M of the free foot owning boundary b (-1: a fixed boundary)
  auto column_of = [&](std::size_t b) { return owner_[b] >= 0 ? column_[std::size_t(owner_[b])] : -1; };
  const int last = n - 1;
  std::array<Eigen::Vector2d, 2> bp0{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  std::array<double, 2> xcs{0, 0};
  for (int a = 0; a < 2; ++a) {
    if (!opt.axes[std::size_t(a)]) {
      out.axis[std::size_t(a)].reset();
      continue;
    }
    AxisPlacement& ap = out.axis[std::size_t(a)] ? *out.axis[std::size_t(a)] : out.axis[std::size_t(a)].emplace();
    // P = K x_f + P_offset (18): a boundary owned by free foot k contributes its Bhat
    // p-column to column k of M and Bhat (R x_ini|end)_axis to the constant; a fixed
    // boundary contributes Bhat p. pdot = 0 at every bound (17). ERRATA E7: M = Bhat K - E.
    ap.problem.M.setZero(2, n);
    Eigen::Vector2d BP0 = Eigen::Vector2d::Zero();  // Bhat P_offset (fixed values + offsets)
    double xc = 0;
    for (std::size_t b = 0; b < nb; ++b) {
      const double value = b < segs_.size() ? segs_[b].zmp_start(a) : segs_.back().zmp_end(a);
      const int col = column_of(b);
      const double offset = col >= 0 ? value - f.steps[std::size_t(owner_[b])].position(a) : value;  // (R x)_axis
      if (col >= 0) ap.problem.M.col(col) += ch.B_hat.col(Eigen::Index(2 * b));
      BP0 += ch.B_hat.col(Eigen::Index(2 * b)) * offset;
      if (b + 1 == nb && opt.terminal == Terminal::Zmp) xc = offset;
    }
    ap.problem.M(0, last) -= 1.0;
    const Eigen::Vector2d N = Eigen::Vector2d(xc, 0.0) - ch.A_hat * X1[std::size_t(a)] - BP0;
    bp0[std::size_t(a)] = BP0;
    xcs[std::size_t(a)] = xc;

    ap.scaling = L;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d c = ap.problem.M.col(i);
      ap.problem.M.col(i) = L * c;  // in place, no temporary matrix
    }
    ap.problem.N = L * N;
    ap.problem.q = Eigen::Map<const Eigen::VectorXd>(weights_.data(), n);
    ap.problem.x_ref.resize(n);
    for (int i = 0; i < n; ++i) ap.problem.x_ref(i) = f.steps[std::size_t(first + i)].position(a);
    ap.problem.lo.resize(0);
    ap.problem.hi.resize(0);
    ap.bounded = placement_bounds(f, opt, out.free_steps, a, ap.problem);
    if (ap.bounded)
      ap.solution = solve_bounded_qp(ap.problem);
    else
      solve_equality_qp(ap.problem, ap.solution);
  }
  constrain(f, opt, out);
  for (int a = 0; a < 2; ++a) {
    if (!out.axis[std::size_t(a)]) continue;
    AxisPlacement& ap = *out.axis[std::size_t(a)];
    for (int i = 0; i < n; ++i) out.result.steps[std::size_t(first + i)].position(a) = ap.solution.x(i);
    // terminal residual through (14) in unscaled units: X(T_{m+1}) = Ahat X1 + Bhat P
    const Eigen::Vector2d& BP0 = bp0[std::size_t(a)];
    const double xc = xcs[std::size_t(a)];
    Eigen::Vector2d XT = ch.A_hat * X1[std::size_t(a)];
    XT += BP0;
    for (std::size_t b = 0; b < nb; ++b)
      if (const int col = column_of(b); col >= 0) XT += ch.B_hat.col(Eigen::Index(2 * b)) * ap.solution.x(col);
    ap.terminal_residual = XT - Eigen::Vector2d(ap.solution.x(last) + xc, 0.0);
  }
}

namespace {

// The position of document step k that the limits see, given the free steps' solution x
// (per axis) or the document.
Eigen::Vector2d limited_position(const plan::Footsteps& f, const PlacementOptions& opt, const std::vector<int>& column,
                                 const std::array<std::optional<AxisPlacement>, 2>& axis, int k) {
  Eigen::Vector2d p = f.steps[std::size_t(k)].position.head<2>();
  if (const int c = column[std::size_t(k)]; c >= 0)
    for (int a = 0; a < 2; ++a)
      if (axis[std::size_t(a)]) p(a) = axis[std::size_t(a)]->solution.x(c);
  if (std::size_t(k) < opt.offsets.size()) p += opt.offsets[std::size_t(k)];
  return p;
}

constexpr double kRowTolerance = 1e-9;  ///< m: a per-axis solution this close to a row meets it

}  // namespace

void Replanner::constrain(const plan::Footsteps& f, const PlacementOptions& opt, Placement& out) {
  StepConstraints& sc = out.constraints;
  sc.rows.clear();
  sc.active.clear();
  sc.multiplier.clear();
  sc.coupled = false;
  if (!opt.limits) return;
  const int n = int(out.free_steps.size());
  // a free step the QP may still move (not pinned by lo == hi on every axis it re-plans)
  auto movable = [&](int k) {
    const int c = column_[std::size_t(k)];
    if (c < 0) return false;
    for (int a = 0; a < 2; ++a) {
      const auto& ax = out.axis[std::size_t(a)];
      if (ax && !(ax->problem.lo.size() && ax->problem.lo(c) == ax->problem.hi(c))) return true;
    }
    return false;
  };
  for (int k = 1; k < int(f.steps.size()); ++k)
    if (movable(k) || movable(k - 1)) append_step_rows(*opt.limits, f, k, sc.rows);
  const std::size_t nr = sc.rows.size();
  double worst = 0;
  for (const StepRow& r : sc.rows)
    worst = std::max(worst, row_violation(r, limited_position(f, opt, column_, out.axis, r.step - 1),
                                          limited_position(f, opt, column_, out.axis, r.step)));
  sc.active.assign(nr, Active::None);
  sc.multiplier.assign(nr, 0.0);
  if (worst <= kRowTolerance) return;  // the per-axis solution is the answer
  // One QP over z = [x of the free steps; y of the free steps].
  QpProblem& J = joint_;
  int me = 0;
  for (const auto& ax : out.axis) me += ax ? int(ax->problem.M.rows()) : 0;
  J.x_ref.resize(2 * n);
  J.q.resize(2 * n);
  J.lo.resize(2 * n);
  J.hi.resize(2 * n);
  J.M.setZero(me, 2 * n);
  J.N.resize(me);
  int row = 0;
  for (int a = 0; a < 2; ++a) {
    const auto& ax = out.axis[std::size_t(a)];
    for (int i = 0; i < n; ++i) {
      const double x0 = ax ? ax->problem.x_ref(i) : f.steps[std::size_t(out.free_steps[std::size_t(i)])].position(a);
      J.x_ref(a * n + i) = x0;
      J.q(a * n + i) = weights_[std::size_t(i)];
      const bool bounded = ax && ax->problem.lo.size();
      J.lo(a * n + i) = !ax ? x0 : bounded ? ax->problem.lo(i) : -INFINITY;  // an axis not re-planned stays
      J.hi(a * n + i) = !ax ? x0 : bounded ? ax->problem.hi(i) : INFINITY;
    }
    if (!ax) continue;
    const Eigen::Index rows = ax->problem.M.rows();
    J.M.block(row, a * n, rows, n) = ax->problem.M;
    J.N.segment(row, rows) = ax->problem.N;
    row += int(rows);
  }
  J.G.setZero(Eigen::Index(nr), 2 * n);
  J.g_lo.resize(Eigen::Index(nr));
  J.g_hi.resize(Eigen::Index(nr));
  for (std::size_t j = 0; j < nr; ++j) {
    const StepRow& r = sc.rows[j];
    double constant = 0;  // n . (fixed positions and offsets)
    for (const auto& [k, sign] : {std::pair{r.step, 1.0}, std::pair{r.step - 1, -1.0}}) {
      if (const int c = column_[std::size_t(k)]; c >= 0) {
        J.G(Eigen::Index(j), c) += sign * r.n.x();
        J.G(Eigen::Index(j), n + c) += sign * r.n.y();
      } else {
        constant += sign * r.n.dot(f.steps[std::size_t(k)].position.head<2>());
      }
      if (std::size_t(k) < opt.offsets.size()) constant += sign * r.n.dot(opt.offsets[std::size_t(k)]);
    }
    J.g_lo(Eigen::Index(j)) = r.lo - constant;
    J.g_hi(Eigen::Index(j)) = r.hi - constant;
  }
  solve_qp(J, qp_workspace_, joint_solution_);
  const QpSolution& js = joint_solution_;
  row = 0;
  for (int a = 0; a < 2; ++a) {
    auto& ax = out.axis[std::size_t(a)];
    if (!ax) continue;
    QpSolution& s = ax->solution;
    const Eigen::Index rows = ax->problem.M.rows();
    s.x = js.x.segment(a * n, n);
    s.lambda = js.lambda.segment(row, rows);
    s.mu = js.mu.segment(a * n, n);
    s.active.assign(js.active.begin() + a * n, js.active.begin() + (a + 1) * n);
    s.iterations = js.iterations;
    s.equality_residual = 0;
    for (Eigen::Index k = 0; k < rows; ++k)
      s.equality_residual = std::max(s.equality_residual, std::abs(ax->problem.M.row(k).dot(s.x) - ax->problem.N(k)));
    row += int(rows);
  }
  sc.coupled = true;
  for (std::size_t j = 0; j < nr; ++j) {
    sc.active[j] = js.row_active[j];
    sc.multiplier[j] = js.row_mu(Eigen::Index(j));
  }
}

io::Json placement_to_json(const Placement& p, const plan::Footsteps& reference) {
  io::Json j = {{"free_steps", p.free_steps}, {"terminal", to_string(p.terminal)}};
  const char* names[2] = {"x", "y"};
  for (int a = 0; a < 2; ++a) {
    if (!p.axis[a]) continue;
    const AxisPlacement& ap = *p.axis[a];
    io::Json ax;
    std::vector<double> ref, now, delta, mu;
    std::vector<io::Json> active;
    for (std::size_t i = 0; i < p.free_steps.size(); ++i) {
      ref.push_back(reference.steps[p.free_steps[i]].position(a));
      now.push_back(ap.solution.x(i));
      delta.push_back(now.back() - ref.back());
      mu.push_back(ap.solution.mu.size() ? ap.solution.mu(i) : 0.0);
      const Active act = ap.solution.active.empty() ? Active::None : ap.solution.active[i];
      active.push_back(act == Active::None ? io::Json(nullptr) : io::Json(act == Active::Lower ? "lower" : "upper"));
    }
    ax["reference"] = ref;
    ax["position"] = now;
    ax["delta"] = delta;
    // multipliers of the unscaled constraint M x = N: lambda = L^T lambda_scaled
    const Eigen::VectorXd lam = ap.scaling.transpose() * ap.solution.lambda;
    ax["lambda"] = std::vector<double>(lam.data(), lam.data() + lam.size());
    ax["bound_multipliers"] = mu;
    ax["active_bounds"] = active;
    ax["terminal_residual"] = {ap.terminal_residual(0), ap.terminal_residual(1)};
    ax["bounded"] = ap.bounded;
    ax["iterations"] = ap.solution.iterations;
    j["axes"][names[a]] = ax;
  }
  if (!p.constraints.rows.empty() || p.constraints.coupled) {
    // the step-limit rows the solution holds on (the others are met with room to spare)
    io::Json active = io::Json::array();
    for (std::size_t r = 0; r < p.constraints.rows.size(); ++r) {
      if (p.constraints.active[r] == Active::None) continue;
      const StepRow& row = p.constraints.rows[r];
      active.push_back({{"steps", {row.step - 1, row.step}},
                        {"kind", to_string(row.kind)},
                        {"bound", p.constraints.active[r] == Active::Lower ? "lower" : "upper"},
                        {"value_m", p.constraints.active[r] == Active::Lower ? row.lo : row.hi},
                        {"multiplier", p.constraints.multiplier[r]}});
    }
    j["step_limits"] = {{"rows", p.constraints.rows.size()}, {"coupled", p.constraints.coupled}, {"active", active}};
  }
  return j;
}

}  // namespace gaitkit::react
