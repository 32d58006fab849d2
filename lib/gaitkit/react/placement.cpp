#include "gaitkit/react/placement.h"

#include <cmath>

#include "gaitkit/lipm/chain.h"
#include "gaitkit/plan/layout.h"

namespace gaitkit::react {

const char* to_string(Terminal t) { return t == Terminal::Foot ? "foot" : "zmp"; }

std::vector<int> free_steps(const plan::Footsteps& f) {
  const int first = f.phase == plan::StartPhase::Double ? 2 : 1;
  std::vector<int> out;
  for (int k = first; k < int(f.steps.size()); ++k) out.push_back(k);
  return out;
}

namespace {

// The foot owning each ZMP boundary of the layout (-1: none): an SS segment on foot k
// starts at its ini point and ends at its end point; a DS onto foot k starts at the end
// point of foot k-1 (ERRATA E6, (15)-(16)).
std::vector<int> boundary_owners(const std::vector<plan::SegmentSpec>& segs) {
  std::vector<int> own(segs.size() + 1, -1);
  for (std::size_t j = 0; j < segs.size(); ++j) {
    const auto& s = segs[j];
    own[j] = s.phase == plan::Phase::SS ? s.step : s.step - 1;
    if (s.phase == plan::Phase::SS) own[j + 1] = s.step;
  }
  return own;
}

}  // namespace

Placement place_footsteps(const plan::Footsteps& f, const PlacementOptions& opt) {
  if (f.phase == plan::StartPhase::Rest)
    io::fail(f.source, io::Json::json_pointer("/start/phase"),
             "foot placement needs a \"single\" or \"double\" start (the current state), got \"rest\"");
  const std::vector<int> free = free_steps(f);
  const int n = int(free.size());
  if (n < 2)
    throw NumericalError("foot-placement QP needs at least two free steps, got " + std::to_string(n) +
                         " (with one, M Q^-1 M^T is singular: ERRATA E7)");

  std::vector<double> w = opt.weights;
  if (w.empty() && f.document.contains("qp") && f.document["qp"].contains("weights")) {
    const io::Json& jw = f.document["qp"]["weights"];
    for (const auto& v : jw) w.push_back(v.get<double>());
    if (int(w.size()) != n)
      io::fail(f.source, io::Json::json_pointer("/qp/weights"),
               "expected " + std::to_string(n) + " weights (one per free step), got " + std::to_string(w.size()));
  }
  if (w.empty()) w.assign(n, 1.0);
  if (int(w.size()) != n)
    throw InputError("--weights: expected " + std::to_string(n) + " weights (one per free step), got " +
                     std::to_string(w.size()));
  for (double v : w)
    if (!(v > 0) || !std::isfinite(v)) throw InputError("--weights: weights must be positive numbers");

  const std::vector<plan::SegmentSpec> segs = plan::layout(f);
  const std::vector<int> own = boundary_owners(segs);
  std::vector<lipm::SegmentTiming> timing;
  double S = 0;
  for (const auto& s : segs) {
    timing.push_back({s.omega, s.duration});
    S += s.omega * s.duration;
  }
  const lipm::Chain ch = lipm::chain(timing);  // (14)
  const plan::ComState X1 = plan::initial_com(f, segs);
  const double w_last = segs.back().omega;
  Eigen::Matrix2d L;  // ERRATA E9
  L << std::exp(-S), std::exp(-S) / w_last, 1.0, -1.0 / w_last;

  std::vector<int> col_of(f.steps.size(), -1);
  for (int i = 0; i < n; ++i) col_of[free[i]] = i;

  Placement out;
  out.free_steps = free;
  out.terminal = opt.terminal;
  out.result = f;
  for (int a = 0; a < 2; ++a) {
    if (!opt.axes[a]) continue;
    // P = K x_f + P_offset (18) over all boundaries; fixed boundaries go to N.
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(2 * (segs.size() + 1), n);
    Eigen::VectorXd P0 = Eigen::VectorXd::Zero(2 * (segs.size() + 1));  // fixed values + offsets
    for (std::size_t b = 0; b <= segs.size(); ++b) {
      const double value = b < segs.size() ? segs[b].zmp_start(a) : segs.back().zmp_end(a);
      const int owner = own[b];
      if (owner >= 0 && col_of[owner] >= 0) {
        K(2 * b, col_of[owner]) = 1.0;
        P0(2 * b) = value - f.steps[owner].position(a);  // (R x_ini|end)_axis
      } else {
        P0(2 * b) = value;
      }
      // pdot = 0 at every bound (17)
    }
    const int last = n - 1;
    const double xc = opt.terminal == Terminal::Foot ? 0.0 : P0(2 * segs.size());
    Eigen::MatrixXd M = ch.B_hat * K;  // ERRATA E7: M = Bhat K - E
    M(0, last) -= 1.0;
    Eigen::Vector2d N = Eigen::Vector2d(xc, 0.0) - ch.A_hat * X1[a] - ch.B_hat * P0;

    AxisPlacement ap;
    ap.scaling = L;
    ap.problem.M = L * M;
    ap.problem.N = L * N;
    ap.problem.q = Eigen::Map<const Eigen::VectorXd>(w.data(), n);
    ap.problem.x_ref.resize(n);
    for (int i = 0; i < n; ++i) ap.problem.x_ref(i) = f.steps[free[i]].position(a);
    bool any_bound = false;
    Eigen::VectorXd lo = Eigen::VectorXd::Constant(n, -INFINITY), hi = Eigen::VectorXd::Constant(n, INFINITY);
    for (int i = 0; i < n; ++i) {
      if (opt.max_deviation) {
        lo(i) = ap.problem.x_ref(i) - *opt.max_deviation;
        hi(i) = ap.problem.x_ref(i) + *opt.max_deviation;
        any_bound = true;
      }
      if (opt.use_document_bounds && f.steps[free[i]].bounds[a]) {
        lo(i) = std::max(lo(i), (*f.steps[free[i]].bounds[a])[0]);
        hi(i) = std::min(hi(i), (*f.steps[free[i]].bounds[a])[1]);
        any_bound = true;
      }
      if (lo(i) > hi(i))
        throw NumericalError("infeasible bounds on step " + std::to_string(free[i]) + ": empty interval");
    }
    if (any_bound) {
      ap.problem.lo = lo;
      ap.problem.hi = hi;
    }
    ap.bounded = any_bound;
    ap.solution = any_bound ? solve_bounded_qp(ap.problem) : solve_equality_qp(ap.problem);
    for (int i = 0; i < n; ++i) out.result.steps[free[i]].position(a) = ap.solution.x(i);
    // terminal residual through (14) in unscaled units
    const Eigen::Vector2d XT = ch.A_hat * X1[a] + ch.B_hat * (K * ap.solution.x + P0);
    ap.terminal_residual = XT - Eigen::Vector2d(ap.solution.x(last) + xc, 0.0);
    out.axis[a] = std::move(ap);
  }
  return out;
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
