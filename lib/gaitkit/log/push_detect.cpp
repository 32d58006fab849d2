#include "gaitkit/log/push_detect.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "gaitkit/fit/signals.h"

namespace gaitkit::log {

namespace {

using Axes = std::array<std::vector<double>, 2>;

double sq(double v) { return v * v; }

// Centred moving mean of 2h + 1 samples (truncated at the ends).
std::vector<double> centred_mean(const std::vector<double>& v, std::size_t h) {
  const std::size_t n = v.size();
  std::vector<double> prefix(n + 1, 0.0), out(n);
  for (std::size_t k = 0; k < n; ++k) prefix[k + 1] = prefix[k] + v[k];
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t a = k >= h ? k - h : 0, b = std::min(n - 1, k + h);
    out[k] = (prefix[b + 1] - prefix[a]) / double(b - a + 1);
  }
  return out;
}

std::vector<double> masked(const std::vector<double>& v, const std::vector<bool>& quiet) {
  std::vector<double> out;
  out.reserve(v.size());
  for (std::size_t k = 0; k < v.size(); ++k)
    if (quiet[k]) out.push_back(v[k]);
  return out;
}

// The quiet level over the samples marked quiet; s: the smoothed series minus the baseline.
NoiseLevel quiet_level(const Axes& f, const std::vector<bool>& quiet, std::size_t h, const DetectorOptions& opt,
                       Axes& s) {
  NoiseLevel L;
  double var_s = 0;
  for (int a = 0; a < 2; ++a) {
    const std::vector<double> q = masked(f[a], quiet);
    L.baseline[a] = fit::median(q);
    L.sample_std[a] = fit::mad_sigma(q);
    std::vector<double> centred(f[a].size());
    for (std::size_t k = 0; k < centred.size(); ++k) centred[k] = f[a][k] - L.baseline[a];
    s[a] = centred_mean(centred, h);
    var_s += sq(fit::mad_sigma(masked(s[a], quiet))) / 2;
  }
  L.smoothed_std = std::sqrt(var_s);
  L.quiet_fraction = double(std::count(quiet.begin(), quiet.end(), true)) / double(quiet.size());
  L.threshold_high = std::max(opt.k_sigma * L.smoothed_std, opt.min_force);
  L.threshold_low = L.threshold_high * opt.k_low / opt.k_sigma;
  return L;
}

struct Event {
  std::size_t lo_start = 0, lo_end = 0, first_hi = 0, last_hi = 0, above = 0;
};

// Hysteresis: above T_hi somewhere, extended while above T_lo.
std::vector<Event> events(const std::vector<double>& m, const NoiseLevel& L) {
  std::vector<Event> ev;
  const std::size_t n = m.size();
  std::size_t k = 0;
  while (k < n) {
    if (!(m[k] > L.threshold_high)) {
      ++k;
      continue;
    }
    Event e;
    e.first_hi = k;
    e.lo_start = k;
    const std::size_t floor_k = ev.empty() ? 0 : ev.back().lo_end + 1;
    while (e.lo_start > floor_k && m[e.lo_start - 1] > L.threshold_low) --e.lo_start;
    e.lo_end = k;
    while (e.lo_end + 1 < n && m[e.lo_end + 1] > L.threshold_low) ++e.lo_end;
    for (std::size_t j = e.lo_start; j <= e.lo_end; ++j)
      if (m[j] > L.threshold_high) e.last_hi = j, ++e.above;
    ev.push_back(e);
    k = e.lo_end + 1;
  }
  return ev;
}

std::vector<double> magnitude(const Axes& s) {
  std::vector<double> m(s[0].size());
  for (std::size_t k = 0; k < m.size(); ++k) m[k] = std::hypot(s[0][k], s[1][k]);
  return m;
}

// The period each sample's force is held over: t_{k+1} - t_k (the last: the one before).
std::vector<double> held_periods(const std::vector<double>& t) {
  const std::size_t n = t.size();
  std::vector<double> w(n);
  for (std::size_t k = 0; k + 1 < n; ++k) w[k] = t[k + 1] - t[k];
  w[n - 1] = n > 1 ? w[n - 2] : 0.0;
  return w;
}

// sigma of the impulse per axis over windows of `len` quiet samples (nullopt: too few).
bool quiet_window_std(const Axes& f, const NoiseLevel& L, const std::vector<bool>& quiet, const std::vector<double>& w,
                      std::size_t len, std::array<double, 2>& out) {
  std::array<std::vector<double>, 2> sums;
  std::size_t run = 0;
  std::array<double, 2> acc{};
  for (std::size_t k = 0; k < quiet.size(); ++k) {
    if (!quiet[k]) {
      run = 0, acc = {0, 0};
      continue;
    }
    for (int a = 0; a < 2; ++a) acc[a] += (f[a][k] - L.baseline[a]) * w[k];
    if (++run == len) {
      for (int a = 0; a < 2; ++a) sums[a].push_back(acc[a]);
      run = 0, acc = {0, 0};
    }
  }
  if (sums[0].size() < 8) return false;
  for (int a = 0; a < 2; ++a) {
    double m2 = 0;  // about zero: the baseline is removed
    for (double v : sums[a]) m2 += v * v;
    out[a] = std::sqrt(m2 / double(sums[a].size()));
  }
  return true;
}

// A gradual edge (a half-sine's): the change point lies where the force has risen by about
// nu; the line fitted to the force over the edge's first `len` samples after it (step = +1,
// the onset) or before it (step = -1, the end), extrapolated to zero, moves it to where the
// rise began, by at most `len` samples and not past `limit`. A steep edge (a rectangle's:
// the line starts near the push's mean level) is left alone.
template <class U>
std::size_t extrapolated_edge(const U& u, std::size_t tau, int step, std::size_t len, std::size_t limit, double level,
                              double sigma_u) {
  double sj = 0, su = 0, sjj = 0, sju = 0;
  for (std::size_t j = 0; j < len; ++j) {
    const double v = u(step > 0 ? tau + j : tau - j);
    sj += double(j), su += v, sjj += double(j * j), sju += double(j) * v;
  }
  const double nl = double(len), var = sjj - sj * sj / nl;
  if (!(var > 0)) return tau;
  const double b = (sju - sj * su / nl) / var, a = (su - b * sj) / nl;
  if (!(b > 2 * sigma_u / std::sqrt(var)) || !(a > 0) || !(a < 0.5 * level)) return tau;
  double sse = 0;  // a ramp, not a step the change point came early to (its residual is the step's)
  for (std::size_t j = 0; j < len; ++j) sse += sq(u(step > 0 ? tau + j : tau - j) - a - b * double(j));
  if (!(std::sqrt(sse / nl) < 1.5 * sigma_u)) return tau;
  const std::size_t back = std::min<std::size_t>(len, std::size_t(a / b));
  return step > 0 ? std::max(limit, tau >= back ? tau - back : 0) : std::min(limit, tau + back);
}

}  // namespace

Detection detect_pushes(const std::vector<double>& t, const std::vector<double>& series, int stride,
                        const DetectorOptions& opt) {
  Detection d;
  const std::size_t n = t.size();
  if (n < 3) return d;
  Axes f;
  for (int a = 0; a < 2; ++a) {
    f[a].resize(n);
    for (std::size_t k = 0; k < n; ++k) f[a][k] = series[std::size_t(stride) * k + std::size_t(a)];
  }
  const double dt = (t[n - 1] - t[0]) / double(n - 1);
  const std::size_t h = std::size_t(std::max(0.0, std::round(0.5 * opt.smooth / dt)));
  const std::vector<double> w = held_periods(t);

  // pass 1: every sample; pass 2: outside the events of pass 1 (widened by the guard)
  std::vector<bool> quiet(n, true);
  Axes s;
  NoiseLevel L = quiet_level(f, quiet, h, opt, s);
  std::vector<Event> ev = events(magnitude(s), L);
  if (!ev.empty()) {
    std::vector<bool> q2(n, true);
    for (const Event& e : ev)
      for (std::size_t k = 0; k < n; ++k)
        if (t[k] >= t[e.lo_start] - opt.guard - 0.5 * opt.smooth && t[k] <= t[e.lo_end] + opt.guard + 0.5 * opt.smooth)
          q2[k] = false;
    if (std::count(q2.begin(), q2.end(), true) >= std::ptrdiff_t(n / 10) + 3) {
      quiet = q2;
      L = quiet_level(f, quiet, h, opt, s);
      ev = events(magnitude(s), L);
    }
  }
  d.noise = L;
  const std::vector<double> m = magnitude(s);
  const std::size_t reach = std::size_t(std::llround(0.5 / dt));  // onset and end searched within 0.5 s
  for (std::size_t i = 0; i < ev.size(); ++i) {
    const Event& e = ev[i];
    if (double(e.above) * dt < opt.min_duration - 1e-9 * dt) {
      ++d.rejected;
      continue;
    }
    // direction of the event's force
    std::array<double, 2> D{};
    for (std::size_t k = e.lo_start; k <= e.lo_end; ++k)
      for (int a = 0; a < 2; ++a) D[a] += f[a][k] - L.baseline[a];
    const double Dn = std::hypot(D[0], D[1]);
    const std::array<double, 2> dir = Dn > 0 ? std::array<double, 2>{D[0] / Dn, D[1] / Dn} : std::array<double, 2>{1, 0};
    auto u = [&](std::size_t k) {
      return dir[0] * (f[0][k] - L.baseline[0]) + dir[1] * (f[1][k] - L.baseline[1]);
    };
    const double sigma_u = std::sqrt(sq(dir[0] * L.sample_std[0]) + sq(dir[1] * L.sample_std[1]));
    const double nu = std::max(sigma_u, 1e-3 * L.threshold_high);
    // onset and end: CUSUM change points with drift nu, within the neighbouring events
    const std::size_t lo_limit = std::max(i ? ev[i - 1].lo_end + 1 : std::size_t(0), e.lo_start > reach ? e.lo_start - reach : 0);
    const std::size_t hi_limit = std::min(i + 1 < ev.size() ? ev[i + 1].lo_start - 1 : n - 1, e.lo_end + reach);
    // both scans start inside the push, at the event's peak (the smoothed crossings of
    // T_hi lie up to half the smoothing window outside it)
    std::size_t k_peak = e.first_hi;
    for (std::size_t k = e.first_hi; k <= e.last_hi; ++k)
      if (m[k] > m[k_peak]) k_peak = k;
    DetectedPush p;
    double acc = 0, best = -INFINITY;
    for (std::size_t k = k_peak + 1; k-- > lo_limit;) {
      acc += u(k) - nu;
      if (acc > best) best = acc, p.first = k;
    }
    acc = 0, best = -INFINITY;
    for (std::size_t k = k_peak; k <= hi_limit; ++k) {
      acc += u(k) - nu;
      if (acc > best) best = acc, p.last = k;
    }
    std::size_t extrapolated = 0;  // samples the onset moved back
    {
      double level = 0;
      for (std::size_t k = p.first; k <= p.last; ++k) level += u(k);
      level /= double(p.last - p.first + 1);
      const std::size_t len = std::clamp<std::size_t>((p.last - p.first + 1) / 4, 3, std::size_t(std::llround(0.05 / dt)) + 3);
      if (p.last >= p.first + 2 * len) {
        const std::size_t first = extrapolated_edge(u, p.first, +1, len, lo_limit, level, nu);
        p.last = extrapolated_edge(u, p.last, -1, len, hi_limit, level, nu);
        extrapolated = p.first - first;
        p.first = first;
      }
    }
    for (std::size_t k = p.first; k <= p.last; ++k) {
      for (int a = 0; a < 2; ++a) p.impulse[a] += (f[a][k] - L.baseline[a]) * w[k];
      p.peak = std::max(p.peak, m[k]);
    }
    p.onset = t[p.first];
    p.end = t[p.last] + w[p.last];
    p.impulse_norm = std::hypot(p.impulse[0], p.impulse[1]);
    p.direction = std::atan2(p.impulse[1], p.impulse[0]);
    if (p.direction < 0) p.direction += 2 * std::numbers::pi;
    // uncertainty from the quiet level
    p.white_noise_std = !quiet_window_std(f, L, quiet, w, p.last - p.first + 1, p.impulse_axis_std);
    if (p.white_noise_std) {
      double w2 = 0;
      for (std::size_t k = p.first; k <= p.last; ++k) w2 += w[k] * w[k];
      for (int a = 0; a < 2; ++a) p.impulse_axis_std[a] = L.sample_std[a] * std::sqrt(w2);
    }
    const double J = p.impulse_norm, sx = p.impulse_axis_std[0], sy = p.impulse_axis_std[1];
    p.impulse_std = J > 0 ? std::sqrt(sq(p.impulse[0] * sx) + sq(p.impulse[1] * sy)) / J : std::hypot(sx, sy);
    p.direction_std = J > 0 ? std::sqrt(sq(p.impulse[1] * sx) + sq(p.impulse[0] * sy)) / (J * J) : std::numbers::pi;
    p.peak_std = L.smoothed_std;
    double slope = 0;  // the rising edge of the smoothed projection
    for (std::size_t k = p.first; k + 1 <= std::min(p.last, p.first + 2 * h + 2) && k + 1 < n; ++k) {
      const double dp = dir[0] * (s[0][k + 1] - s[0][k]) + dir[1] * (s[1][k + 1] - s[1][k]);
      slope = std::max(slope, dp / (t[k + 1] - t[k]));
    }
    const double sigma_sp = L.smoothed_std;  // per axis, so along any unit direction
    // the change point's own scatter (the quiet side's random walk against the drift nu:
    // (sigma_u / nu)^2 samples) and the edge's rise through the noise
    const double cusum = dt * sq(sigma_u / nu), rise = slope > 0 ? sigma_sp / slope : 0.0;
    // an extrapolated edge: its shape is not known, half the extrapolation counted
    p.onset_std = std::max(dt / std::sqrt(12.0), std::hypot(cusum, rise, 0.5 * double(extrapolated) * dt));
    d.pushes.push_back(p);
  }
  return d;
}

}  // namespace gaitkit::log
