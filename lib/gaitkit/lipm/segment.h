#pragma once
// The closed-form COG of one segment, one axis (paper Sec. IV-A).
//
// On segment j the ZMP p(tau) is a polynomial and omega = omega_j is constant, so
// x'' = omega^2 (x - p) has the exact solution (13)
//     x(tau) = V cosh(omega tau) + W sinh(omega tau) + q(tau),
// q = p + p''/omega^2 + p''''/omega^4 the polynomial particular solution. We store the
// homogeneous part in the equivalent, well-conditioned exponential basis
//     x(tau) = q(tau) + alpha e^{omega (tau - T)} + beta e^{-omega tau},
// whose two functions are bounded by 1 on [0, T] (no cancellation between large cosh
// and sinh terms on long segments). V = alpha e^{-omega T} + beta,
// W = alpha e^{-omega T} - beta.
#include "gaitkit/lipm/polynomial.h"

namespace gaitkit::lipm {

/// COG position, velocity, acceleration and the ZMP at one instant, one axis.
struct AxisState {
  double x = 0, v = 0, a = 0, p = 0;
};

class AxisSegment {
 public:
  AxisSegment() = default;
  /// Exponential-basis coefficients given directly (used by boundary-value solvers).
  AxisSegment(const Poly& zmp, double omega, double duration, double alpha, double beta);
  /// The segment that starts from COG state (x0, v0): (13) with V, W of (13).
  static AxisSegment from_initial_state(const Poly& zmp, double omega, double duration, double x0,
                                        double v0);

  AxisState at(double tau) const;  ///< exact closed form at local time tau
  /// The same trajectory on [0, new_duration] (alpha re-referenced to the new end).
  AxisSegment truncated(double new_duration) const;
  double omega() const { return omega_; }
  double duration() const { return duration_; }
  const Poly& zmp() const { return zmp_; }
  const Poly& particular() const { return q_; }
  double alpha() const { return alpha_; }
  double beta() const { return beta_; }
  double V() const;  ///< cosh coefficient of (13)
  double W() const;  ///< sinh coefficient of (13)

 private:
  Poly zmp_, q_;
  double omega_ = 1, duration_ = 0, alpha_ = 0, beta_ = 0, decay_ = 1;  // decay_ = e^{-omega T}
};

/// (13) over one step of fixed length h from (x0, v0), for simulators that take many steps
/// with the same omega: cosh(omega h) and sinh(omega h) are computed once.
class ExactStep {
 public:
  ExactStep() = default;
  ExactStep(double omega, double h);
  double omega() const { return omega_; }
  /// The state at local time h for the ZMP polynomial `zmp` (local time 0 at the start).
  AxisState operator()(const Poly& zmp, double x0, double v0) const;

 private:
  double omega_ = 0, h_ = 0, ch_ = 1, sh_ = 0;
};

}  // namespace gaitkit::lipm
