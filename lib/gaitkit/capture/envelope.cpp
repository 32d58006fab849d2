#include "gaitkit/capture/envelope.h"

#include <algorithm>
#include <cmath>

namespace gaitkit::capture {

namespace {

// The least (upper = false) or greatest (upper = true) positions on axis a of the steps up
// to `last` that the reach and the step limits allow; false when they allow none (fixed feet
// too far apart, or a width the limits exclude).
bool corner(const CaptureSchedule& s, int last, int a, bool upper, std::vector<double>& c) {
  c.resize(std::size_t(last) + 1);
  for (int k = 0; k <= last; ++k) c[std::size_t(k)] = s.feet[std::size_t(k)].range[a][upper ? 1 : 0];
  // difference constraints lo_k <= c_k - c_{k-1} <= hi_k (ScheduleFoot::step) between each
  // landing step and the one before it: a lattice; tighten towards its greatest (least)
  // element, forward and backward passes until nothing changes
  const auto tighten = [&](double& x, double bound) {
    const double v = upper ? std::min(x, bound) : std::max(x, bound);
    const bool changed = v != x;
    x = v;
    return changed;
  };
  for (int pass = 0; pass < 2 * int(s.landings.size()) + 2; ++pass) {
    bool changed = false;
    for (int k : s.landings)
      if (k <= last && k >= 1) {
        const Interval& d = s.feet[std::size_t(k)].step[a];
        changed |= tighten(c[std::size_t(k)], c[std::size_t(k) - 1] + d[upper ? 1 : 0]);
      }
    for (auto it = s.landings.rbegin(); it != s.landings.rend(); ++it)
      if (*it <= last && *it >= 1) {
        const Interval& d = s.feet[std::size_t(*it)].step[a];
        changed |= tighten(c[std::size_t(*it) - 1], c[std::size_t(*it)] - d[upper ? 0 : 1]);
      }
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

namespace {

// The timing of the phases up to and including phase P: the durations of the single
// supports are the variables (the walk's, or cells of [lo, hi] with CaptureLimits::single_support).
struct PhaseTiming {
  std::vector<std::size_t> variable;  ///< phases whose duration varies
  std::vector<Interval> range;        ///< their durations' range
};

PhaseTiming phase_timing(const CaptureSchedule& s, std::size_t P) {
  PhaseTiming pt;
  if (!s.single_support) return pt;
  for (std::size_t i = 0; i < P; ++i) {
    const SchedulePhase& ph = s.phases[i];
    if (!ph.single) continue;
    // the single support in progress ends after t0
    const double lo = std::max((*s.single_support)[0], i == 0 ? s.t0 - ph.t_begin + 1e-9 : 0.0);
    pt.variable.push_back(i);
    pt.range.push_back({lo, std::max(lo, (*s.single_support)[1])});
  }
  return pt;
}

}  // namespace

CaptureEnvelope capture_envelope(const CaptureSchedule& s, const PushLoad& load, const CaptureLimits& limits) {
  CaptureEnvelope env;
  const double w = s.omega, t0 = s.t0;
  const int n_max = std::min(limits.max_steps, int(s.landings.size()));
  constexpr double kCell = 0.02;       // s: the cells of the durations' ranges (timing bounds)
  constexpr double kMaxCells = 8000;   // the most cells over all durations of one number of steps
  std::vector<double> c;
  std::vector<std::array<double, 4>> H;  // per phase: the support's bounds (x lo, x hi, y lo, y hi) at the corners
  std::vector<double> E(s.phases.size()), grow;  // per phase: e^{-w (T_j - t0)}; its widening over a cell
  for (int k = 0; k <= n_max; ++k) {
    CaptureRegion r;
    r.steps = k;
    const int landing = k == 0 ? -1 : s.landings[std::size_t(k) - 1];
    std::size_t P = 0;  // the phase kept: the double support onto the k-th landing (k = 0: the one at t0)
    if (k > 0)
      while (s.phases[P].landing != landing) ++P;
    const int last = k == 0 ? *std::max_element(s.stance.begin(), s.stance.end()) : landing;
    const PhaseTiming pt = phase_timing(s, P);
    r.t_capture = std::max(k == 0 ? t0 : s.feet[std::size_t(landing)].landing, load.t_end);
    // the supports' bounds per axis at the near (lower) and far (upper) corner of the reach
    H.assign(P + 1, {});
    std::array<bool, 2> reachable{true, true};
    for (int a = 0; a < 2; ++a)
      for (int side = 0; side < 2 && reachable[a]; ++side) {
        reachable[a] = corner(s, last, a, side == 1, c);
        for (std::size_t i = 0; i <= P && reachable[a]; ++i)
          H[i][2 * a + side] = support_bound(s, s.phases[i].feet, c, a, side == 1);
      }
    // over the cells of the durations (one point without timing freedom): the region's
    // bounds at the cell's centre, widened by what the rest of the cell can add
    std::vector<int> n_cells, idx(pt.variable.size(), 0);
    std::vector<double> cell;
    // cells of at most kCell, fewer when the durations are many (at most kMaxCells points in all)
    const int per_variable =
        pt.variable.empty() ? 1 : std::max(1, int(std::floor(std::pow(kMaxCells, 1.0 / double(pt.variable.size())))));
    for (const Interval& rg : pt.range) {
      n_cells.push_back(std::clamp(int(std::ceil((rg[1] - rg[0]) / kCell)), 1, per_variable));
      cell.push_back((rg[1] - rg[0]) / n_cells.back());
    }
    // per phase start: how much earlier or later the cell lets it be, and the widening factor
    grow.assign(P + 1, 0);
    {
      double slack = 0;
      std::size_t v = 0;
      for (std::size_t i = 0; i <= P; ++i) {
        grow[i] = std::expm1(w * slack);
        if (v < pt.variable.size() && pt.variable[v] == i) slack += 0.5 * cell[v++];
      }
    }
    std::array<double, 4> bound{INFINITY, -INFINITY, INFINITY, -INFINITY};  // x lo, x hi, y lo, y hi
    for (;;) {
      double t = s.phases[0].t_begin;
      std::size_t v = 0;
      for (std::size_t i = 0; i <= P; ++i) {
        E[i] = i == 0 ? 1.0 : std::exp(-w * (t - t0));  // e^{-w (T_i - t0)}
        double d = s.phases[i].t_end - s.phases[i].t_begin;
        if (v < pt.variable.size() && pt.variable[v] == i) {
          d = pt.range[v][0] + (idx[v] + 0.5) * cell[v];
          ++v;
        }
        t += d;
      }
      for (int q = 0; q < 4; ++q) {
        if (!reachable[q / 2]) continue;
        // sum_j W_j H_j, W_j = E_j - E_{j+1}, W_P = E_P
        double sum = 0, widen = 0;
        for (std::size_t i = 0; i <= P; ++i) {
          const double W = E[i] - (i < P ? E[i + 1] : 0.0);
          if (W > 0) sum += W * H[i][q];
          // E_i moves by at most E_i (e^{w s_i} - 1) over the cell
          if (i > 0 && grow[i] > 0 && std::isfinite(H[i][q]) && std::isfinite(H[i - 1][q]))
            widen += std::abs(H[i][q] - H[i - 1][q]) * E[i] * grow[i];
        }
        bound[q] = q % 2 == 0 ? std::min(bound[q], sum - widen) : std::max(bound[q], sum + widen);
      }
      std::size_t j = 0;
      while (j < idx.size() && ++idx[j] == n_cells[j]) idx[j++] = 0;
      if (j == idx.size()) break;
    }
    for (int a = 0; a < 2; ++a)
      r.xi0[a] = reachable[a] ? Interval{bound[2 * a] - load.shift(a), bound[2 * a + 1] - load.shift(a)}
                              : Interval{INFINITY, -INFINITY};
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
