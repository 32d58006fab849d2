#pragma once
// Conversion of the external force to a ZMP disturbance and the distribution between
// feedback and reactive stepping (Sec. V).
//
// (26)-(27), ERRATA E11: with r = x_B - x_zmp and Fz = M (g + zdd_B) the total vertical
// force (not the ~0 vertical component of the push),
//   p_dis_x = -(r x F)_y / Fz,   p_dis_y = +(r x F)_x / Fz.
// A horizontal push F_x at height h is then p_dis_x = -h F_x / (M g).
//
// (28), ERRATA E12: e = (x_dis - p_dis) + xdot_dis / w; alpha = (e - X_upper)/e above
// the upper bound, (e - X_lower)/e below the lower bound, 0 inside. The feedback keeps
// (1 - alpha) e (exactly at the bound); the reactive step gets x(T1) += alpha x_dis,
// xdot(T1) += alpha xdot_dis, i.e. a capture-point shift alpha (x_dis + xdot_dis / w)
// (this implementation hands the planner that shift, as the paper does; it differs
// from alpha e by alpha p_dis).
#include <Eigen/Core>
#include <array>

namespace gaitkit::control {

/// (26)-(27), ERRATA E11, for both axes: returns (p_dis_x, p_dis_y).
Eigen::Vector2d zmp_disturbance(const Eigen::Vector3d& base, const Eigen::Vector3d& zmp, const Eigen::Vector3d& force,
                                double mass, double gravity, double base_zdd = 0.0);

/// The printed (26)-(27) with F_z,ext in the denominator (printed-vs-corrected tests only).
Eigen::Vector2d zmp_disturbance_as_printed(const Eigen::Vector3d& base, const Eigen::Vector3d& zmp,
                                           const Eigen::Vector3d& force);

struct Selection {
  double e = 0;      ///< selector value (x_dis - p_dis) + xdot_dis / w
  double alpha = 0;  ///< share handed to the reactive step
  int side = 0;      ///< -1 below the lower bound, +1 above the upper, 0 inside
  double feedback_share() const { return (1 - alpha) * e; }
};

/// (28), ERRATA E12, one axis; bounds relative to the ZMP, lower <= 0 <= upper.
Selection select(double x_dis, double xdot_dis, double p_dis, double omega, double lower, double upper);

}  // namespace gaitkit::control
