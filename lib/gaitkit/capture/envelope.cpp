#include "gaitkit/capture/envelope.h"

#include <algorithm>
#include <cmath>

namespace gaitkit::capture {

namespace {

// The least (upper = false) or greatest (upper = true) positions on axis a of the steps up
// to `last` that the reach allows; false when it allows none (max_step with fixed feet too far apart).
bool corner(const CaptureSchedule& s, int last, int a, bool upper, std::vector<double>& c) {
  c.resize(std::size_t(last) + 1);
  for (int k = 0; k <= last; ++k) c[std::size_t(k)] = s.feet[std::size_t(k)].range[a][upper ? 1 : 0];
  if (!s.max_step) return true;
  const double ms = *s.max_step;
  // difference constraints |c_k - c_{k-1}| <= ms between each landing step and the one before
  // it: tighten towards the lattice's greatest (least) element, a forward and a backward pass
  const auto tighten = [&](double& x, double bound) {
    const double v = upper ? std::min(x, bound) : std::max(x, bound);
    const bool changed = v != x;
    x = v;
    return changed;
  };
  const double sign = upper ? 1.0 : -1.0;
  for (int pass = 0; pass < 4; ++pass) {
    bool changed = false;
    for (int k : s.landings)
      if (k <= last) changed |= tighten(c[std::size_t(k)], c[std::size_t(k) - 1] + sign * ms);
    for (auto it = s.landings.rbegin(); it != s.landings.rend(); ++it)
      if (*it <= last) changed |= tighten(c[std::size_t(*it) - 1], c[std::size_t(*it)] + sign * ms);
    if (!changed) break;
  }
  for (int k = 0; k <= last; ++k) {
    const Interval& r = s.feet[std::size_t(k)].range[a];
    if (!(c[std::size_t(k)] >= r[0] - 1e-12 && c[std::size_t(k)] <= r[1] + 1e-12)) return false;
  }
  return true;
}

// The support's bound on axis a with the feet at c: the largest hi (upper) or smallest lo.
double support_bound(const CaptureSchedule& s, const std::vector<int>& feet, const std::vector<double>& c, int a,
                     bool upper) {
  double b = upper ? -INFINITY : INFINITY;
  for (int f : feet) {
    const double e = c[std::size_t(f)] + s.feet[std::size_t(f)].sole[a][upper ? 1 : 0];
    b = upper ? std::max(b, e) : std::min(b, e);
  }
  return b;
}

}  // namespace

double CaptureRegion::margin(const Eigen::Vector2d& xi) const {
  double m = INFINITY;
  for (int a = 0; a < 2; ++a) m = std::min({m, xi(a) - xi0[a][0], xi0[a][1] - xi(a)});
  return m;
}

std::optional<int> CaptureEnvelope::capturable_steps(const Eigen::Vector2d& xi0) const {
  for (const auto& r : regions)
    if (r.contains(xi0)) return r.steps;
  return std::nullopt;
}

CaptureEnvelope capture_envelope(const CaptureSchedule& s, const PushLoad& load, const CaptureLimits& limits) {
  CaptureEnvelope env;
  const double w = s.omega, t0 = s.t0;
  const auto discount = [&](double t) { return std::exp(-w * (t - t0)); };
  const int n_max = std::min(limits.max_steps, int(s.landings.size()));
  std::vector<double> c;
  for (int k = 0; k <= n_max; ++k) {
    CaptureRegion r;
    r.steps = k;
    const int landing = k == 0 ? -1 : s.landings[std::size_t(k) - 1];
    const double t_land = k == 0 ? t0 : s.feet[std::size_t(landing)].landing;
    const std::vector<int> kept = k == 0 ? s.stance : std::vector<int>{landing - 1, landing};
    r.t_capture = std::max(t_land, load.t_end);
    const int last = k == 0 ? *std::max_element(s.stance.begin(), s.stance.end()) : landing;
    for (int a = 0; a < 2; ++a) {
      for (int side = 0; side < 2; ++side) {
        const bool upper = side == 1;
        if (!corner(s, last, a, upper, c)) {
          r.xi0[a] = {INFINITY, -INFINITY};
          break;
        }
        // sum_j W_j bound_j over the walk's pieces up to the landing, the kept support
        // from there to tau and at tau (envelope.h)
        double sum = 0;
        for (const SchedulePiece& p : s.pieces) {
          if (!(p.t_begin < t_land)) break;
          const double e = std::min(p.t_end, t_land);
          sum += (discount(p.t_begin) - discount(e)) * support_bound(s, p.feet, c, a, upper);
        }
        // the kept support: W = (discount(t_land) - discount(tau)) from the landing to tau,
        // + discount(tau) at tau
        sum += discount(t_land) * support_bound(s, kept, c, a, upper);
        r.xi0[a][side] = sum - load.shift(a);
      }
    }
    env.regions.push_back(r);
  }
  return env;
}

std::optional<int> push_capturability(const plan::Footsteps& walk, const plan::Plan& plan, const robot::Robot& robot,
                                      const sim::SimPush& push, double dt, const CaptureLimits& limits) {
  const double omega = plan.segments()[plan.segment_at(std::clamp(push.onset, plan.t_begin(), plan.t_end()))].spec.omega;
  const PushLoad load = sampled_push_load(push, dt, robot.mass, omega);
  const CaptureSchedule s = capture_schedule(walk, plan, robot, load.t_begin, limits);
  return capture_envelope(s, load, limits).capturable_steps(s.xi0);
}

}  // namespace gaitkit::capture
