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
    for (int i = 0; i < n; ++i) out.result.steps[std::size_t(first + i)].position(a) = ap.solution.x(i);
    // terminal residual through (14) in unscaled units: X(T_{m+1}) = Ahat X1 + Bhat P
    Eigen::Vector2d XT = ch.A_hat * X1[std::size_t(a)] + BP0;
    for (std::size_t b = 0; b < nb; ++b)
      if (const int col = column_of(b); col >= 0) XT += ch.B_hat.col(Eigen::Index(2 * b)) * ap.solution.x(col);
    ap.terminal_residual = XT - Eigen::Vector2d(ap.solution.x(last) + xc, 0.0);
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
  return j;
}

}  // namespace gaitkit::react
