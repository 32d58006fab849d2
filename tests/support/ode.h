#pragma once
// Independent numerical reference for the closed forms: classical RK4 integration of the
// LIPM x'' = omega^2 (x - p(t)) for an arbitrary ZMP function p.
#include <functional>

namespace gaitkit::test {

struct OdeState {
  double x, v;
};

/// Integrates from (x0, v0) at t = 0 to t = T with n RK4 steps.
inline OdeState integrate_lipm(double omega, const std::function<double(double)>& p, OdeState s, double T, int n) {
  const double h = T / n, w2 = omega * omega;
  auto f = [&](double t, const OdeState& y) { return OdeState{y.v, w2 * (y.x - p(t))}; };
  double t = 0;
  for (int i = 0; i < n; ++i) {
    const OdeState k1 = f(t, s);
    const OdeState k2 = f(t + h / 2, {s.x + h / 2 * k1.x, s.v + h / 2 * k1.v});
    const OdeState k3 = f(t + h / 2, {s.x + h / 2 * k2.x, s.v + h / 2 * k2.v});
    const OdeState k4 = f(t + h, {s.x + h * k3.x, s.v + h * k3.v});
    s.x += h / 6 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x);
    s.v += h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v);
    t = (i + 1) * h;
  }
  return s;
}

}  // namespace gaitkit::test
