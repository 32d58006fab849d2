// Preview control of the cart-table model: Kajita et al., "Biped walking pattern
// generation by using preview control of zero-moment point", ICRA 2003, with the
// optimal preview servo of Katayama et al., "Design of an optimal controller for a
// discrete-time system subject to previewable demand", Int. J. Control 41(3), 1985.
// This is the "preview control" the paper (Morisawa et al., IROS 2010, Sec. II, Fig. 2)
// compares its analytic solution with.
//
// Derivation (one axis; see preview.h for A, B, C). The servo (incremental) system of
// Katayama has state xt(k) = [p(k); dX(k)], p = C X the ZMP, dX(k) = X(k) - X(k-1), and
// input du(k) = u(k) - u(k-1):
//   xt(k+1) = At xt(k) + Bt du(k),   At = [[1, C A], [0, A]],   Bt = [C B; B],
// with cost sum Q (p - p_ref)^2 + R du^2, i.e. Qt = diag(Q, 0, 0, 0). With P the
// stabilising solution of the DARE
//   P = At' P At - At' P Bt (R + Bt' P Bt)^-1 Bt' P At + Qt,
// s = R + Bt' P Bt, K = Bt' P At / s = [G_i, G_x] and the closed loop Ac = At - Bt K:
//
//  (a) incremental law (LQ tracking of the level p_ref, Katayama):
//        du(k) = -G_i p(k) - G_x dX(k) - sum_{j>=1} G_d(j) p_ref(k+j),
//        G_d(j) = -Q Bt' (Ac')^{j-1} I1 / s,                      I1 = [1, 0, 0, 0]';
//  (b) summed over time (error e = p - p_ref; the form of Kajita 2003):
//        u(k) = -G_i sum_{i<=k} e(i) - G_x X(k) - sum_{j=1..N} G_p(j) p_ref(k+j),
//        G_p(j) = -Bt' (Ac')^{j-1} P I1 / s,  so G_p(1) = -G_i.
// Since P I1 - Ac' P I1 = Qt I1 (the DARE written as P = Ac' P At + Qt, with At I1 = I1),
// the two are tied by G_d(j) = G_p(j) - G_p(j+1): the gains of (a) are the differences of
// those of (b) along the preview index, and G_p(j) = -G_i - sum_{i<j} G_d(i).
//
// Finite horizon. (a) and (b) are equivalent for an infinite preview. Truncated at N, the
// time difference of (b) is du(k) = -G_i e(k) - G_x dX(k) - sum_{j<=N} G_p(j) dp_ref(k+j)
// with dp_ref(k+j) = p_ref(k+j) - p_ref(k+j-1): Katayama's incremental law with the
// increments beyond the horizon taken as zero (the reference held), and with the same
// gains G_p. It only involves differences, so it is translation invariant; (a) truncated
// is not (its gains do not sum to -G_i), so gd is the published gain sequence and a
// check of the DARE, while step() applies (b). (b) itself carries a level: since
// G_x(1) + sum_{j>=1} G_p(j) = 0 but the sum stops at N, a cart at rest at x = c over a
// constant reference c with a zero error sum gets u = -c (G_x(1) + sum_{j<=N} G_p(j)) =
// c sum_{j>N} G_p(j) != 0 (-288 c for the figures below: a ZMP jump of 0.12 m per metre
// on the first sample). Rest is the equilibrium of (b) with a zero error sum only at the
// origin, so write_preview_trajectory_csv runs the controller in coordinates relative to
// the first reference ZMP (the exact equivalent of starting (b) with the consistent
// error sum, i.e. of the incremental law started at rest).
//
// Sign convention and the published figures. Everything is stored in the "minus"
// convention of PreviewController::step (u = ... - sum gp(j-1) p_ref(k+j)): gp(j-1) =
// G_p(j), gd(j-1) = G_d(j). jrl-walkgen (OptimalControllerSolver; test data
// TestRiccatiEquationWeightsWithoutInitialPose, T = 0.005, z_c = 0.814, g = 9.8, Q = 1,
// R = 1e-6, N = 320) writes u = -Ks sum e - Kx X + sum F(j) p_ref(k+j) with a "plus", so
//   F(j)          = -gp(j-1):  618.556, 777.45, 952.24, 1082.22   (j = 1..4; F(1) = G_i
//                              multiplies p_ref(k+1); p_ref(k) is in the summed error),
//   F(j) - F(j+1) = -gd(j-1): -158.893, -174.790, -129.983        (j = 1..3),
//   Ks = gi = 618.556,  Kx = gx = [72738.07, 21565.61, 177.089],
// and F(320) = -gp(319) = 5.04108 (the same truncation at N).
#include "gaitkit/plan/preview.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "gaitkit/io/error.h"
#include "gaitkit/io/json.h"
#include "gaitkit/plan/plan_io.h"

namespace gaitkit::plan {

namespace {

using Mat4 = Eigen::Matrix4d;
using Vec4 = Eigen::Vector4d;

/// Cart-table model discretised with a jerk held over tau (the exact ZOH solution).
void cart_table(double tau, Eigen::Matrix3d& A, Eigen::Vector3d& B) {
  A << 1, tau, tau * tau / 2, 0, 1, tau, 0, 0, 1;
  B << tau * tau * tau / 6, tau * tau / 2, tau;
}

struct Augmented {
  Mat4 A = Mat4::Zero();
  Vec4 B = Vec4::Zero();
  Mat4 Q = Mat4::Zero();
};

/// Katayama's servo system [p; dX] for the cart table (see the top of this file).
Augmented augmented_system(const PreviewParams& prm) {
  Eigen::Matrix3d A;
  Eigen::Vector3d B;
  cart_table(prm.dt, A, B);
  const Eigen::RowVector3d C(1.0, 0.0, -prm.com_height / prm.gravity);
  Augmented s;
  s.A(0, 0) = 1.0;
  s.A.block<1, 3>(0, 1) = C * A;
  s.A.block<3, 3>(1, 1) = A;
  s.B(0) = C * B;
  s.B.tail<3>() = B;
  s.Q(0, 0) = prm.q;
  return s;
}

/// DARE residual ||At'PAt - At'PBt s^-1 Bt'PAt + Qt - P||_F.
double dare_residual(const Augmented& s, double r, const Mat4& P) {
  const double den = r + s.B.dot(P * s.B);
  const Eigen::RowVector4d BPA = s.B.transpose() * P * s.A;
  const Mat4 rhs = s.A.transpose() * P * s.A - BPA.transpose() * BPA / den + s.Q;
  return (rhs - P).norm();
}

/// Stabilising solution of the DARE by the structured doubling algorithm (Chu, Fan and
/// Lin, "A structure-preserving doubling algorithm for discrete-time algebraic Riccati
/// equations", Linear Algebra Appl. 396, 2005): with A0 = At, G0 = Bt R^-1 Bt', H0 = Qt,
///   W = (I + G H)^-1,  A <- A W A,  G <- G + A W G A',  H <- H + A' H W A,
/// H converges quadratically to P (G stays symmetric positive semidefinite, H too). The
/// result is polished by Riccati fixed-point steps, which only lower the residual.
Mat4 solve_dare(const Augmented& s, double r) {
  const double eps = std::numeric_limits<double>::epsilon();
  Mat4 A = s.A, G = s.B * s.B.transpose() / r, H = s.Q;
  const Mat4 I = Mat4::Identity();
  bool converged = false;
  double prev = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 100 && !converged; ++it) {
    const Eigen::PartialPivLU<Mat4> lu(I + G * H);
    const Mat4 WA = lu.solve(A);  // (I + G H)^-1 A
    const Mat4 WG = lu.solve(G);  // (I + G H)^-1 G
    const Mat4 Hn = H + A.transpose() * H * WA;
    const Mat4 Gn = G + A * WG * A.transpose();
    const Mat4 An = A * WA;
    if (!Hn.allFinite() || !Gn.allFinite() || !An.allFinite()) break;
    // Converged at machine precision, or the update stagnates at the rounding level.
    const double rel = (Hn - H).norm() / Hn.norm();
    converged = rel <= 8 * eps || (rel <= 1e-10 && rel >= prev);
    prev = rel;
    H = 0.5 * (Hn + Hn.transpose());
    G = 0.5 * (Gn + Gn.transpose());
    A = An;
  }
  if (!converged) throw NumericalError("preview control: the Riccati equation (DARE) did not converge");
  // Fixed-point polish: P <- At' P At - ... + Qt, kept while it lowers the residual.
  Mat4 P = H;
  double res = dare_residual(s, r, P);
  for (int it = 0; it < 8; ++it) {
    const double den = r + s.B.dot(P * s.B);
    const Eigen::RowVector4d BPA = s.B.transpose() * P * s.A;
    Mat4 Pn = s.A.transpose() * P * s.A - BPA.transpose() * BPA / den + s.Q;
    Pn = 0.5 * (Pn + Pn.transpose());
    const double rn = dare_residual(s, r, Pn);
    if (!(rn < res)) break;
    P = Pn;
    res = rn;
  }
  // The residual relative to P, at machine precision with headroom for the rounding of
  // the 4x4 products (the closed loop's stability is checked by preview_gains).
  if (!(res <= 1e-9 * P.norm()))
    throw NumericalError("preview control: the Riccati equation (DARE) did not converge (residual " +
                         std::to_string(res / P.norm()) + " relative)");
  return P;
}

}  // namespace

PreviewGains preview_gains(const PreviewParams& prm) {
  if (!(prm.dt > 0) || !std::isfinite(prm.dt)) throw InputError("preview control: expected a positive period dt");
  if (!(prm.com_height > 0) || !(prm.gravity > 0)) throw InputError("preview control: expected positive z_c and g");
  if (!(prm.q > 0) || !(prm.r > 0)) throw InputError("preview control: expected positive weights Q and R");
  if (!(prm.horizon > 0)) throw InputError("preview control: expected a positive preview horizon");
  const long n = std::lround(prm.horizon / prm.dt);
  if (n < 1 || n > 10'000'000) throw InputError("preview control: horizon / dt out of range");

  const Augmented s = augmented_system(prm);
  PreviewGains g;
  g.riccati = solve_dare(s, prm.r);
  const Mat4& P = g.riccati;
  const double den = prm.r + s.B.dot(P * s.B);
  const Eigen::RowVector4d K = s.B.transpose() * P * s.A / den;  // [G_i, G_x]
  g.gi = K(0);
  g.gx = K.tail<3>();
  const Mat4 Ac = s.A - s.B * K;
  // The stabilising solution: the closed loop of the augmented system is stable.
  const double radius = Ac.eigenvalues().cwiseAbs().maxCoeff();
  if (!(radius < 1.0))
    throw NumericalError("preview control: the Riccati solution does not stabilise the servo system (spectral radius " +
                         std::to_string(radius) + ")");
  const Mat4 AcT = Ac.transpose();

  // G_p(j) = -Bt'(Ac')^{j-1} P I1 / s and G_d(j) = -Q Bt'(Ac')^{j-1} I1 / s, j = 1..N,
  // both propagated by Ac' (two independent recursions; their tie G_d(j) = G_p(j) -
  // G_p(j+1) is checked by the tests). Truncated at N as in Kajita 2003 (see the top).
  g.gp.resize(n);
  g.gd.resize(n);
  Vec4 vp = P.col(0);
  Vec4 vd = Vec4::UnitX() * prm.q;
  for (long j = 0; j < n; ++j) {
    g.gp(j) = -s.B.dot(vp) / den;
    g.gd(j) = -s.B.dot(vd) / den;
    vp = AcT * vp;
    vd = AcT * vd;
  }
  return g;
}

PreviewController::PreviewController(const PreviewParams& params, const PreviewGains& gains)
    : params_(params), gains_(gains) {
  cart_table(params.dt, A_, B_);
  C_ << 1.0, 0.0, -params.com_height / params.gravity;
  x_[0].setZero();
  x_[1].setZero();
}

namespace {

/// Grid of t_k = k dt over [0, span] as in Sampler: the index of the last grid sample
/// and whether `span` itself is off the grid.
struct Grid {
  std::size_t last = 0;
  bool off_grid = false;
};

Grid time_grid(double span, double dt) {
  constexpr double kGridTol = 1e-9;  // as Sampler: relative tolerance for "on the grid"
  if (!(dt > 0) || !std::isfinite(dt)) throw InputError("expected a positive sampling period");
  const double ratio = span / dt, r = std::round(ratio);
  Grid g;
  if (std::abs(ratio - r) <= kGridTol * std::max(1.0, ratio)) {
    g.last = std::size_t(r);
  } else {
    g.last = std::size_t(std::floor(ratio));
    g.off_grid = true;
  }
  return g;
}

}  // namespace

std::array<std::vector<double>, 2> reference_zmp_samples(const Footsteps& f, double dt, std::size_t extra) {
  const std::vector<SegmentSpec> specs = layout(f);
  double total = 0;
  for (const SegmentSpec& s : specs) total += s.duration;
  const Grid grid = time_grid(total, dt);
  const std::size_t count = grid.last + 1;
  std::array<std::vector<double>, 2> ref;
  for (auto& r : ref) r.reserve(count + extra);
  // Walk the segments in order: O(1) per sample. A sample on a boundary belongs to the
  // segment starting there (the nominal ZMP is continuous, so this only picks the poly).
  std::size_t seg = 0;
  double t_start = 0, t_end = specs[0].duration;
  for (std::size_t k = 0; k < count; ++k) {
    const double t = double(k) * dt;
    while (seg + 1 < specs.size() && t >= t_end - 1e-9 * dt) {
      ++seg;
      t_start = t_end;
      t_end += specs[seg].duration;
    }
    const double tau = std::clamp(t - t_start, 0.0, specs[seg].duration);
    for (int a = 0; a < 2; ++a) ref[a].push_back(specs[seg].zmp[a](tau));
  }
  for (int a = 0; a < 2; ++a) {
    const double hold = specs.back().zmp[a](specs.back().duration);
    ref[a].insert(ref[a].end(), extra, hold);
  }
  return ref;
}

void write_preview_trajectory_csv(const Footsteps& f, const Plan& analytic, double dt, io::OutputFile& out) {
  if (f.phase != StartPhase::Rest)
    io::fail(f.source, io::Json::json_pointer("/start/phase"), "preview control needs a \"rest\" plan");
  if (analytic.segments().empty()) throw InputError(f.source + ": /steps: the plan has no segments");

  PreviewParams prm;
  prm.dt = dt;
  prm.com_height = analytic.segments().front().spec.height;
  prm.gravity = f.gravity;
  prm.q = 1.0;
  prm.r = 1e-6;
  prm.horizon = 1.6;
  const PreviewGains gains = preview_gains(prm);
  PreviewController ctl(prm, gains);
  const std::size_t n = std::size_t(ctl.horizon_samples());

  const std::array<std::vector<double>, 2> ref = reference_zmp_samples(f, dt, n + 1);
  const double t0 = analytic.t_begin(), t_end = analytic.t_end();
  const Grid grid = time_grid(t_end - t0, dt);
  // Start at rest over the first reference ZMP. The controller runs in coordinates
  // relative to it (the cart table is translation invariant), where rest with a zero error
  // sum is its equilibrium (see the top of this file).
  const std::array<double, 2> origin{ref[0][0], ref[1][0]};
  for (int a = 0; a < 2; ++a) ctl.set_state(a, Eigen::Vector3d::Zero());

  const Eigen::RowVector3d C(1.0, 0.0, -prm.com_height / prm.gravity);
  const auto& segs = analytic.segments();
  std::size_t k = 0, seg = 0;
  const std::size_t count = grid.last + 1 + (grid.off_grid ? 1 : 0);
  // Cart state at the last grid sample and the jerk held after it, for the off-grid
  // final time (the ZOH cart table is exact between samples).
  std::array<Eigen::Vector3d, 2> x_last;
  std::array<double, 2> u_last{0, 0};

  auto fill_meta = [&](PlanState& s, double t) {
    while (seg + 1 < segs.size() && t >= segs[seg].t_end() - 1e-9 * dt) ++seg;
    const Segment& sg = segs[seg];
    const double tau = t - sg.t_start;
    s.t = t;
    s.segment = seg;
    s.phase = sg.spec.phase;
    s.com_z = sg.spec.com_z_start + (sg.spec.com_z_end - sg.spec.com_z_start) * (tau / sg.spec.duration);
  };
  auto fill_axis = [&](PlanState& s, int a, const Eigen::Vector3d& x) {
    lipm::AxisState& st = s.axis[a];
    st.x = x(0) + origin[a];
    st.v = x(1);
    st.a = x(2);
    st.p = C * x + origin[a];
  };

  write_trajectory_csv(
      [&](PlanState& s) {
        if (k >= count) return false;
        if (k <= grid.last) {
          fill_meta(s, t0 + double(k) * dt);
          for (int a = 0; a < 2; ++a) fill_axis(s, a, ctl.state(a));
          // Advance the controller over [t_k, t_k+1) with the window p_ref(k..k+N).
          for (int a = 0; a < 2; ++a) x_last[a] = ctl.state(a);
          const std::size_t base = k;
          ctl.step([&](int a, int j) { return ref[a][base + std::size_t(j)] - origin[a]; });
          for (int a = 0; a < 2; ++a) u_last[a] = (ctl.state(a)(2) - x_last[a](2)) / dt;
        } else {
          // The final time, off the grid: tau after the last grid sample, same jerk.
          const double tau = t_end - (t0 + double(grid.last) * dt);
          Eigen::Matrix3d At;
          Eigen::Vector3d Bt;
          cart_table(tau, At, Bt);
          fill_meta(s, t_end);
          for (int a = 0; a < 2; ++a) fill_axis(s, a, At * x_last[a] + Bt * u_last[a]);
        }
        ++k;
        return true;
      },
      dt, out);
}

}  // namespace gaitkit::plan
