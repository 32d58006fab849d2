#pragma once
// Preview control of the cart-table model (Kajita et al. 2003, ICRA), the classical
// pattern generator the paper compares against ("preview control", Sec. II, Fig. 2).
//
// Per axis, cart state X = [x, xdot, xddot], jerk input u, sampling period T:
//   X(k+1) = A X(k) + B u(k),  p(k) = C X(k),
//   A = [[1, T, T^2/2], [0, 1, T], [0, 0, 1]], B = [T^3/6, T^2/2, T]^T, C = [1, 0, -z_c/g].
// The servo form (Katayama et al. 1985) augments the state with the ZMP (incremental
// form): state [p(k), dX(k)] with dX(k) = X(k) - X(k-1), input du(k) = u(k) - u(k-1),
// cost sum Q (p - p_ref)^2 + R du^2. The discrete algebraic Riccati equation of the
// augmented system gives
//   u(k) = -G_i sum_{i<=k} (p(i) - p_ref(i)) - G_x X(k) - sum_{j=1..N} G_p(j) p_ref(k+j)
// (cumulative form; N = horizon / T). The DARE is solved here (no external control
// library), by the structured doubling algorithm / iteration to machine precision.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "gaitkit/io/output.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/plan.h"

namespace gaitkit::plan {

struct PreviewParams {
  double dt = 0.005;        ///< control period T, s
  double com_height = 0.8;  ///< z_c, m
  double gravity = 9.81;    ///< g, m/s^2
  double q = 1.0;           ///< weight on the ZMP tracking error
  double r = 1e-6;          ///< weight on the jerk increment
  double horizon = 1.6;     ///< preview time, s
};

struct PreviewGains {
  double gi = 0;                                      ///< gain on the summed ZMP error
  Eigen::RowVector3d gx = Eigen::RowVector3d::Zero();  ///< state gain on [x, xdot, xddot]
  /// Cumulative-form preview gains on p_ref(k+j), j = 1..N (index j-1), signed as in step().
  Eigen::VectorXd gp;
  /// The same preview in Katayama's form du(k) = -gi p(k) - gx dX(k) - sum_j gd(j-1) p_ref(k+j)
  /// (exact for an infinite horizon; step() uses gp): gd(j-1) = gp(j-1) - gp(j), see preview.cpp.
  Eigen::VectorXd gd;
  /// Solution P of the DARE of the augmented 4-state system (ZMP first).
  Eigen::Matrix4d riccati = Eigen::Matrix4d::Zero();
};

/// Solves the DARE and returns the gains. Throws NumericalError if it does not converge.
PreviewGains preview_gains(const PreviewParams& params);

/// The preview controller for both axes x and y (one code path over the axis index).
/// Holds the cart state and the summed error, so it can be stopped at any sample and
/// continued with another reference (gait-react's immediate modification). The summed
/// error starts at zero: rest over a constant reference is then an equilibrium only at the
/// origin, so run it relative to the start point (see preview.cpp).
class PreviewController {
 public:
  PreviewController(const PreviewParams& params, const PreviewGains& gains);
  /// Cart state [x, xdot, xddot] of axis a.
  const Eigen::Vector3d& state(int a) const { return x_[a]; }
  void set_state(int a, const Eigen::Vector3d& x) { x_[a] = x; }
  /// One control period. ref(a, j) returns p_ref(k + j) of axis a for j = 0..N
  /// (j = 0 is the current sample). Returns the ZMP C X(k) before the update.
  template <class Ref>
  std::array<double, 2> step(const Ref& ref);
  const PreviewParams& params() const { return params_; }
  const PreviewGains& gains() const { return gains_; }
  /// Number of preview samples N.
  int horizon_samples() const { return int(gains_.gp.size()); }

 private:
  PreviewParams params_;
  PreviewGains gains_;
  Eigen::Matrix3d A_;
  Eigen::Vector3d B_;
  Eigen::RowVector3d C_;
  std::array<Eigen::Vector3d, 2> x_;
  std::array<double, 2> err_sum_{0, 0};
};

/// The reference ZMP of a footstep plan sampled at t_k = k dt over the plan and
/// extended by `extra` samples holding the final value (for the preview window):
/// the nominal ZMP of layout() (zero-velocity cubics between the footstep points,
/// held in rest segments), per axis.
std::array<std::vector<double>, 2> reference_zmp_samples(const Footsteps& f, double dt, std::size_t extra);

/// gait-plan --method preview: runs the preview controller over a rest plan from rest
/// at start.zmp and streams the trajectory in gait-plan's CSV format (phase labels and
/// COG height from `analytic`, the same plan's analytic solution). InputError for
/// non-rest plans.
void write_preview_trajectory_csv(const Footsteps& f, const Plan& analytic, double dt, io::OutputFile& out);

template <class Ref>
std::array<double, 2> PreviewController::step(const Ref& ref) {
  std::array<double, 2> zmp{};
  const int n = horizon_samples();
  for (int a = 0; a < 2; ++a) {
    const double p = C_ * x_[a];
    zmp[a] = p;
    err_sum_[a] += p - ref(a, 0);
    double preview = 0;
    for (int j = 1; j <= n; ++j) preview += gains_.gp(j - 1) * ref(a, j);
    const double u = -gains_.gi * err_sum_[a] - gains_.gx * x_[a] - preview;
    x_[a] = A_ * x_[a] + B_ * u;
  }
  return zmp;
}

}  // namespace gaitkit::plan
