#include "gaitkit/lipm/polynomial.h"

namespace gaitkit::lipm {

Poly Poly::operator+(const Poly& o) const {
  Poly r;
  for (int i = 0; i < kSize; ++i) r.c[i] = c[i] + o.c[i];
  return r;
}

Poly Poly::operator*(double k) const {
  Poly r;
  for (int i = 0; i < kSize; ++i) r.c[i] = c[i] * k;
  return r;
}

// (11) with the coefficients of (13); ERRATA E4 (correct as printed).
Poly zmp_cubic(double p0, double v0, double p1, double v1, double T) {
  Poly p;
  p.c[0] = p0;
  p.c[1] = v0;
  p.c[2] = (3 * (p1 - p0) - (v1 + 2 * v0) * T) / (T * T);
  p.c[3] = (-2 * (p1 - p0) + (v1 + v0) * T) / (T * T * T);
  return p;
}

Poly shifted(const Poly& p, double t0) {
  // c_k = p^(k)(t0) / k!
  Poly q;
  q.c[0] = p(t0);
  q.c[1] = p.d1(t0);
  q.c[2] = p.d2(t0) / 2;
  q.c[3] = (6 * p.c[3] + 24 * p.c[4] * t0) / 6;
  q.c[4] = p.c[4];
  return q;
}

Poly quartic_bump(double T) {
  // tau^2 (T - tau)^2 = T^2 tau^2 - 2 T tau^3 + tau^4
  Poly p;
  p.c[2] = T * T;
  p.c[3] = -2 * T;
  p.c[4] = 1;
  return p;
}

// (13): x = V cosh + W sinh + (a0 + 2 a2/w^2) + (a1 + 6 a3/w^2) tau + a2 tau^2 + a3 tau^3,
// extended by the quartic term: p = a4 tau^4 adds a4 (tau^4 + 12 tau^2/w^2 + 24/w^4).
Poly lipm_particular(const Poly& p, double omega) {
  const double iw2 = 1.0 / (omega * omega);
  Poly q = p;
  q.c[0] += 2 * p.c[2] * iw2 + 24 * p.c[4] * iw2 * iw2;
  q.c[1] += 6 * p.c[3] * iw2;
  q.c[2] += 12 * p.c[4] * iw2;
  return q;
}

}  // namespace gaitkit::lipm
