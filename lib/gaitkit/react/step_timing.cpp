#include "gaitkit/react/step_timing.h"

#include <algorithm>
#include <cmath>

namespace gaitkit::react {

TimingChoice choose_remaining_time(double cost, double omega, double elapsed, double tau_c, double tau_0, double dt,
                                   const TimingLimits& limits) {
  const auto ticks = [&](double t) { return std::llround(t / dt); };
  // bounds in whole periods of the single support: [min, max] and at least one period left
  const long long n_elapsed = ticks(elapsed), n_cur = ticks(elapsed + tau_c);
  if (n_cur <= n_elapsed) return {tau_c, elapsed + tau_c, false};  // less than a period left: the foot lands now
  const long long n_lo = std::max(n_elapsed + 1, (long long)std::ceil(limits.min_single_support / dt - 1e-9));
  const long long n_hi = std::max(n_lo, (long long)std::floor(limits.max_single_support / dt + 1e-9));
  const auto J = [&](double tau) { return cost * std::exp(2 * omega * (tau - tau_c)) + limits.weight * (tau - tau_0) * (tau - tau_0); };
  const auto dJ = [&](double tau) { return 2 * omega * cost * std::exp(2 * omega * (tau - tau_c)) + 2 * limits.weight * (tau - tau_0); };
  double lo = double(n_lo) * dt - elapsed, hi = double(n_hi) * dt - elapsed;
  double tau = lo;
  if (dJ(lo) < 0) {
    if (dJ(hi) <= 0) {
      tau = hi;
    } else {
      for (int it = 0; it < 60; ++it) {  // J' increasing: bisection on its root
        const double mid = 0.5 * (lo + hi);
        (dJ(mid) < 0 ? lo : hi) = mid;
      }
      tau = 0.5 * (lo + hi);
    }
  }
  // the better of the two neighbouring ticks, within the bounds
  long long n = std::clamp(ticks(elapsed + tau), n_lo, n_hi);
  const long long n_other = std::clamp(n + (double(n) * dt - elapsed > tau ? -1 : 1), n_lo, n_hi);
  if (J(double(n_other) * dt - elapsed) < J(double(n) * dt - elapsed)) n = n_other;
  TimingChoice c;
  c.changed = n != n_cur;
  c.remaining = c.changed ? double(n) * dt - elapsed : tau_c;
  c.duration = c.changed ? double(n) * dt : elapsed + tau_c;
  return c;
}

plan::Footsteps with_single_support(const plan::Footsteps& walk, int step, double duration) {
  plan::Footsteps w = walk;
  w.steps[std::size_t(step)].single_support = duration;
  return w;
}

}  // namespace gaitkit::react
