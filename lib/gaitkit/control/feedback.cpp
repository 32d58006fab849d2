#include "gaitkit/control/feedback.h"

#include <Eigen/Eigenvalues>
#include <algorithm>

#include "gaitkit/io/error.h"
#include <unsupported/Eigen/MatrixFunctions>

namespace gaitkit::control {

// (9), ERRATA E1.
FeedbackGains gains_for_poles(const Poles& p, double w) {
  for (const auto& z : p)
    if (!(z.real() < 0)) throw InputError("feedback poles must have negative real parts");
  const std::complex<double> s1 = p[0] + p[1] + p[2];
  const std::complex<double> s2 = p[0] * p[1] + p[1] * p[2] + p[0] * p[2];
  const std::complex<double> s3 = p[0] * p[1] * p[2];
  const double tol = 1e-9 * (1 + std::abs(s1) + std::abs(s2) + std::abs(s3));
  if (std::abs(s1.imag()) > tol || std::abs(s2.imag()) > tol || std::abs(s3.imag()) > tol)
    throw InputError("complex feedback poles must come as a conjugate pair");
  const double w2 = w * w;
  FeedbackGains k;
  k.k1 = -s1.real() - s3.real() / w2;
  k.k2 = s2.real() / w2 + 1;
  k.k3 = s1.real();
  return k;
}

FeedbackGains gains_for_poles(double a, double b, double c, double w) {
  return gains_for_poles(Poles{a, b, c}, w);
}

Eigen::Matrix3d closed_loop_matrix(const FeedbackGains& k, double w) {
  Eigen::Matrix3d A;
  A << 0, 1, 0, w * w, 0, -w * w, k.k1, k.k2, k.k3;
  return A;
}

Poles poles_for_gains(const FeedbackGains& k, double w) {
  Eigen::EigenSolver<Eigen::Matrix3d> es(closed_loop_matrix(k, w));
  Poles p;
  for (int i = 0; i < 3; ++i) p[i] = es.eigenvalues()(i);
  std::sort(p.begin(), p.end(), [](auto a, auto b) { return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag(); });
  return p;
}

Eigen::Matrix3d closed_loop_transition(const FeedbackGains& k, double w, double dt) {
  return (closed_loop_matrix(k, w) * dt).exp();
}

void open_loop_zoh(double w, double dt, Eigen::Matrix3d& Phi, Eigen::Vector3d& Gamma) {
  // exp([[A, B], [0, 0]] dt) = [[Phi, Gamma], [0, 1]]
  Eigen::Matrix4d Aug = Eigen::Matrix4d::Zero();
  Aug.topLeftCorner<3, 3>() << 0, 1, 0, w * w, 0, -w * w, 0, 0, 0;
  Aug(2, 3) = 1;
  const Eigen::Matrix4d E = (Aug * dt).exp();
  Phi = E.topLeftCorner<3, 3>();
  Gamma = E.topRightCorner<3, 1>();
}

FeedbackGains sampled_gains_for_poles(const Poles& p, double w, double dt) {
  gains_for_poles(p, w);  // validates the poles
  Eigen::Matrix3d Phi;
  Eigen::Vector3d G;
  open_loop_zoh(w, dt, Phi, G);
  // desired characteristic polynomial prod (z - e^{p dt}) applied to Phi (Ackermann)
  Eigen::Matrix3cd phi = Eigen::Matrix3cd::Identity();
  for (const auto& pole : p) phi = phi * (Phi.cast<std::complex<double>>() - std::exp(pole * dt) * Eigen::Matrix3cd::Identity());
  Eigen::Matrix3d C;
  C << G, Phi * G, Phi * Phi * G;
  const Eigen::RowVector3d Ka = Eigen::RowVector3d(0, 0, 1) * C.inverse() * phi.real();
  // Ackermann places Phi - Gamma Ka; the law here is u = +K z (ERRATA E1 sign): K = -Ka
  return {-Ka(0), -Ka(1), -Ka(2)};
}

Poles poles_for_sampled_gains(const FeedbackGains& k, double w, double dt) {
  Eigen::Matrix3d Phi;
  Eigen::Vector3d G;
  open_loop_zoh(w, dt, Phi, G);
  const Eigen::Matrix3d cl = Phi + G * Eigen::RowVector3d(k.k1, k.k2, k.k3);
  Eigen::EigenSolver<Eigen::Matrix3d> es(cl);
  Poles out;
  for (int i = 0; i < 3; ++i) out[i] = std::log(std::complex<double>(es.eigenvalues()(i))) / dt;
  std::sort(out.begin(), out.end(), [](auto a, auto b) { return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag(); });
  return out;
}

}  // namespace gaitkit::control
