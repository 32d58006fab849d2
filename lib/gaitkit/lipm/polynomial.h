#pragma once
// Polynomials of degree <= 4 in the local time of a segment, tau = t - T_j.
// The ZMP of a segment is such a polynomial: the cubic of (11) on ordinary segments,
// a quartic on the boundary-value segments of a rest-to-rest plan (reference [9]).
#include <array>

namespace gaitkit::lipm {

struct Poly {
  static constexpr int kSize = 5;  ///< coefficients c[0] + c[1] tau + ... + c[4] tau^4
  std::array<double, kSize> c{};

  double operator()(double tau) const {
    return c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * c[4])));
  }
  double d1(double tau) const { return c[1] + tau * (2 * c[2] + tau * (3 * c[3] + tau * 4 * c[4])); }
  double d2(double tau) const { return 2 * c[2] + tau * (6 * c[3] + tau * 12 * c[4]); }

  Poly operator+(const Poly& o) const;
  Poly operator*(double k) const;
};

/// The cubic (11) with coefficients (13) (ERRATA E4: correct as printed) that goes from
/// (p0, v0) at tau = 0 to (p1, v1) at tau = T.
Poly zmp_cubic(double p0, double v0, double p1, double v1, double T);

/// The same polynomial in the local time s = tau - tau0: q(s) = p(tau0 + s) (Taylor shift).
Poly shifted(const Poly& p, double tau0);

/// tau^2 (T - tau)^2: the quartic that vanishes with zero slope at both ends; adding a
/// multiple of it to a ZMP keeps its boundary values and velocities (reference [9]).
Poly quartic_bump(double T);

/// The polynomial particular solution q of x'' = w^2 (x - p): q = p + p''/w^2 + p''''/w^4.
/// For a cubic p this is the polynomial part of (13).
Poly lipm_particular(const Poly& p, double omega);

}  // namespace gaitkit::lipm
