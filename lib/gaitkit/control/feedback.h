#pragma once
// Disturbance suppression by state feedback (Sec. III).
//
// The disturbance state z = [x_dis, xdot_dis, p_dis] obeys (4)-(6):
//   d/dt z = [[0, 1, 0], [w^2, 0, -w^2], [0, 0, 0]] z + [0, 0, 1]^T u.
// The characteristic polynomial (8) and the printed gains belong to
//   u = +k1 x_dis + k2 xdot_dis + k3 p_dis       (ERRATA E1; (7) prints a minus sign),
// and for closed-loop poles a, b, c (9):
//   k1 = -(a+b+c) - abc/w^2,  k2 = (ab+bc+ca)/w^2 + 1,  k3 = a+b+c.
// A complex pair (a, b) = (re +- i im) gives the same real gains (symmetric functions).
#include <Eigen/Core>
#include <array>
#include <complex>

namespace gaitkit::control {

struct FeedbackGains {
  double k1 = 0, k2 = 0, k3 = 0;
};

using Poles = std::array<std::complex<double>, 3>;

/// Gains (9) for the requested poles (ERRATA E1 sign). Poles must have negative real
/// parts and come as a real triple or one real pole plus a conjugate pair (InputError
/// otherwise).
FeedbackGains gains_for_poles(const Poles& poles, double omega);
FeedbackGains gains_for_poles(double a, double b, double c, double omega);

/// The closed-loop matrix [[0,1,0],[w^2,0,-w^2],[k1,k2,k3]] (ERRATA E1).
Eigen::Matrix3d closed_loop_matrix(const FeedbackGains& k, double omega);

/// The poles of a gain set (eigenvalues of closed_loop_matrix), sorted by real part.
Poles poles_for_gains(const FeedbackGains& k, double omega);

/// u of the corrected law (7), ERRATA E1.
inline double feedback_input(const FeedbackGains& k, double x_dis, double xdot_dis, double p_dis) {
  return k.k1 * x_dis + k.k2 * xdot_dis + k.k3 * p_dis;
}

/// The ZMP of the limit poles {0, -w, -inf} (10), ERRATA E2: constant x0 + v0/w.
inline double limit_zmp(double x0, double v0, double omega) { return x0 + v0 / omega; }

/// Exact discretisation of (6) in closed loop over dt: z(t+dt) = exp(A_cl dt) z(t).
Eigen::Matrix3d closed_loop_transition(const FeedbackGains& k, double omega, double dt);

/// Zero-order-hold discretisation of the open loop (6) over dt: z+ = Phi z + Gamma u.
void open_loop_zoh(double omega, double dt, Eigen::Matrix3d& Phi, Eigen::Vector3d& Gamma);

/// Gains of the sampled-data law (u computed every dt and held, as a controller runs):
/// Ackermann's formula on the ZOH discretisation places the closed-loop eigenvalues of
/// Phi + Gamma K exactly at e^{pole dt}, so the loop decays with the requested continuous
/// poles; they tend to the gains (9) as dt -> 0 (differences O(pole dt)).
FeedbackGains sampled_gains_for_poles(const Poles& poles, double omega, double dt);

/// The continuous poles log(eig(Phi + Gamma K)) / dt realised by sampled-data gains.
Poles poles_for_sampled_gains(const FeedbackGains& k, double omega, double dt);

}  // namespace gaitkit::control
