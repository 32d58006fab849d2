#include "gaitkit/lipm/segment.h"

#include <cmath>

namespace gaitkit::lipm {

AxisSegment::AxisSegment(const Poly& zmp, double omega, double duration, double alpha, double beta)
    : zmp_(zmp),
      q_(lipm_particular(zmp, omega)),
      omega_(omega),
      duration_(duration),
      alpha_(alpha),
      beta_(beta),
      decay_(std::exp(-omega * duration)) {}

// (13), ERRATA E4: V = x0 - q(0) (= x0 - p(0) - 2 a2/w^2), W = (v0 - q'(0))/w.
AxisSegment AxisSegment::from_initial_state(const Poly& zmp, double omega, double duration, double x0,
                                            double v0) {
  const Poly q = lipm_particular(zmp, omega);
  const double V = x0 - q(0), W = (v0 - q.d1(0)) / omega;
  // V cosh + W sinh = ((V+W)/2) e^{w tau} + ((V-W)/2) e^{-w tau}
  const double alpha = 0.5 * (V + W) * std::exp(omega * duration);
  const double beta = 0.5 * (V - W);
  return AxisSegment(zmp, omega, duration, alpha, beta);
}

AxisState AxisSegment::at(double tau) const {
  const double eu = std::exp(omega_ * (tau - duration_));
  const double es = std::exp(-omega_ * tau);
  AxisState s;
  s.p = zmp_(tau);
  s.x = q_(tau) + alpha_ * eu + beta_ * es;
  s.v = q_.d1(tau) + omega_ * (alpha_ * eu - beta_ * es);
  s.a = omega_ * omega_ * (s.x - s.p);
  return s;
}

AxisSegment AxisSegment::truncated(double new_duration) const {
  // alpha e^{w (tau - T)} = alpha e^{w (T' - T)} e^{w (tau - T')}
  return AxisSegment(zmp_, omega_, new_duration, alpha_ * std::exp(omega_ * (new_duration - duration_)), beta_);
}

double AxisSegment::V() const { return alpha_ * decay_ + beta_; }
double AxisSegment::W() const { return alpha_ * decay_ - beta_; }

ExactStep::ExactStep(double omega, double h)
    : omega_(omega), h_(h), ch_(std::cosh(omega * h)), sh_(std::sinh(omega * h)) {}

// (13), ERRATA E4: x = q + V cosh + W sinh with V = x0 - q(0), W = (v0 - q'(0)) / omega.
AxisState ExactStep::operator()(const Poly& zmp, double x0, double v0) const {
  const Poly q = lipm_particular(zmp, omega_);
  const double V = x0 - q(0), W = (v0 - q.d1(0)) / omega_;
  AxisState s;
  s.p = zmp(h_);
  s.x = q(h_) + V * ch_ + W * sh_;
  s.v = q.d1(h_) + omega_ * (V * sh_ + W * ch_);
  s.a = omega_ * omega_ * (s.x - s.p);
  return s;
}

}  // namespace gaitkit::lipm
