#include "gaitkit/fit/signals.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "gaitkit/io/error.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/sim/contact.h"
#include "gaitkit/sim/sensors.h"

namespace gaitkit::fit {

TimeSteps time_steps(const std::vector<double>& t) {
  TimeSteps s;
  const std::size_t n = t.size();
  s.dt.resize(n);
  const double nominal = (t[n - 1] - t[0]) / double(n - 1);
  for (std::size_t k = 1; k < n; ++k) {
    s.dt[k] = t[k] - t[k - 1];
    if (std::abs(s.dt[k] - nominal) > 1e-6 * nominal) s.uniform = false;
  }
  if (s.uniform) std::fill(s.dt.begin(), s.dt.end(), nominal);
  s.dt[0] = s.uniform ? nominal : s.dt[1];
  return s;
}

LogContext log_context(const Log& log, const std::string& who) {
  if (!log.robot)
    throw InputError(log.source + ": no robot model: the log has no sidecar (" + log.source +
                     ".meta.json) with a robot and none was given; needed by " + who + " for the mass");
  LogContext c;
  c.mass = log.robot->mass;
  const std::size_t n = log.rows;
  const auto& t = log[Sig::time];
  c.dt = time_steps(t).dt;
  c.height.resize(n);
  c.omega.resize(n);
  if (log.walk) {
    const plan::Plan p = plan::plan_analytic(*log.walk);
    c.gravity = log.walk->gravity;
    c.omega_nominal = p.segments().front().spec.omega;
    for (std::size_t k = 0; k < n; ++k) {
      const auto& seg = p.segments()[p.segment_at(std::clamp(t[k], p.t_begin(), p.t_end()))];
      c.height[k] = seg.spec.height;
      c.omega[k] = seg.spec.omega;
    }
    c.source = "robot (" + log.robot_source + ") + walk (" + log.walk_source + ")";
  } else {
    c.gravity = log.robot->gravity;
    const double h = log.robot->com_height;
    c.omega_nominal = std::sqrt(c.gravity / h);
    std::fill(c.height.begin(), c.height.end(), h);
    std::fill(c.omega.begin(), c.omega.end(), c.omega_nominal);
    c.source = "robot (" + log.robot_source + ") only: constant COG height, no walk";
  }
  return c;
}

std::vector<double> raw_external_force(const Log& log, const LogContext& ctx, const std::string& who) {
  const Sig need[9] = {Sig::rf_fx, Sig::rf_fy, Sig::rf_fz, Sig::lf_fx, Sig::lf_fy,
                       Sig::lf_fz, Sig::imu_ax, Sig::imu_ay, Sig::imu_az};
  std::array<const std::vector<double>*, 9> s{};
  for (int i = 0; i < 9; ++i) s[i] = &log.require(need[i], who + " (raw F_ext (24) from the sensors)");
  std::vector<double> u(3 * log.rows);
  const double gz[3] = {0, 0, ctx.gravity};
  for (std::size_t k = 0; k < log.rows; ++k)
    for (int c = 0; c < 3; ++c)  // (24), ERRATA E10: M (xdd_B + g) - F_R - F_L, same operation order as the estimator
      u[3 * k + c] = ctx.mass * ((*s[6 + c])[k] + gz[c]) - (*s[c])[k] - (*s[3 + c])[k];
  return u;
}

namespace {
// The segment of the plan at each tick of the log.
std::vector<std::size_t> segments_of_ticks(const plan::Plan& p, const std::vector<double>& t) {
  std::vector<std::size_t> s(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) s[k] = p.segment_at(std::clamp(t[k], p.t_begin(), p.t_end()));
  return s;
}
}  // namespace

std::vector<double> measured_zmp(const Log& log, const std::string& who) {
  if (!log.contact_walk() || !log.robot)
    throw InputError(log.source + ": the measured ZMP from the ankle wrenches needs the walk (the foot positions) and "
                     "the robot, which the log does not have; or read the measured ZMP from the log (signals zmp_x, "
                     "zmp_y) instead");
  // right (robot side index 0) then left (1): f_x, f_y, f_z, t_x, t_y
  const Sig need[2][5] = {{Sig::rf_fx, Sig::rf_fy, Sig::rf_fz, Sig::rf_tx, Sig::rf_ty},
                          {Sig::lf_fx, Sig::lf_fy, Sig::lf_fz, Sig::lf_tx, Sig::lf_ty}};
  std::array<std::array<const std::vector<double>*, 5>, 2> w{};
  for (int sd = 0; sd < 2; ++sd)
    for (int i = 0; i < 5; ++i) w[sd][i] = &log.require(need[sd][i], who + " (the measured ZMP from the ankle wrenches)");
  const plan::Footsteps& walk = *log.contact_walk();
  const plan::Plan p = plan::plan_analytic(walk);
  const std::vector<std::size_t> segs = segments_of_ticks(p, log[Sig::time]);
  std::vector<double> z(2 * log.rows);
  for (std::size_t k = 0; k < log.rows; ++k) {
    const std::size_t si = segs[k];
    const plan::Segment& seg = p.segments()[si];
    const auto on = sim::feet_by_side(walk, sim::feet_in_contact(seg, si, walk.steps.size()));
    std::array<sim::Wrench, 2> wrench;
    std::array<Eigen::Vector3d, 2> sensor{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    for (std::size_t sd = 0; sd < 2; ++sd) {
      if (!on[sd]) continue;
      wrench[sd].force = {(*w[sd][0])[k], (*w[sd][1])[k], (*w[sd][2])[k]};
      wrench[sd].torque = {(*w[sd][3])[k], (*w[sd][4])[k], 0.0};
      sensor[sd] = sim::sensor_position(*log.robot, *on[sd]);
    }
    Eigen::Vector2d zmp;
    if (sim::measured_zmp(wrench[0], sensor[0], wrench[1], sensor[1], seg.spec.zmp_start.z(), zmp,
                          {on[0] != nullptr, on[1] != nullptr})) {
      z[2 * k] = zmp.x(), z[2 * k + 1] = zmp.y();
    } else {  // no loaded foot: the previous value
      z[2 * k] = k ? z[2 * k - 2] : 0.0, z[2 * k + 1] = k ? z[2 * k - 1] : 0.0;
    }
  }
  return z;
}

SupportTrack support_track(const Log& log) {
  SupportTrack s;
  if (!log.contact_walk() || !log.robot) return s;
  const plan::Footsteps& walk = *log.contact_walk();
  const plan::Plan p = plan::plan_analytic(walk);
  for (std::size_t i = 0; i < p.segments().size(); ++i)
    s.polygons.push_back(
        sim::support_polygon(*log.robot, walk, sim::feet_in_contact(p.segments()[i], i, walk.steps.size())));
  s.of_tick = segments_of_ticks(p, log[Sig::time]);
  return s;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + long(m), v.end());
  return v[m];
}

double mad_sigma(const std::vector<double>& v) {
  const double med = median(v);
  std::vector<double> d(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) d[i] = std::abs(v[i] - med);
  return 1.4826 * median(d);
}

PushDetection detect_push(const std::vector<double>& t, const std::vector<double>& series, int stride,
                          double threshold, double floor) {
  PushDetection d;
  const std::size_t n = t.size();
  if (n < 3) return d;
  const double dt = (t[n - 1] - t[0]) / double(n - 1);
  const std::size_t W = std::min(n, std::max<std::size_t>(1, std::size_t(std::llround(0.05 / dt))));
  std::vector<double> mag(n, 0.0);  // only where a full window of W samples exists
  for (int c = 0; c < 2; ++c) {
    std::vector<double> x(n);
    for (std::size_t k = 0; k < n; ++k) x[k] = series[std::size_t(stride) * k + std::size_t(c)];
    const double med = median(x);
    std::vector<double> ma(n);
    double acc = 0;
    for (std::size_t k = 0; k < n; ++k) {  // trailing moving mean of W samples
      acc += x[k] - med;
      if (k >= W) acc -= x[k - W] - med;
      ma[k] = acc / double(W);
    }
    for (std::size_t k = W - 1; k < n; ++k) mag[k] = std::max(mag[k], std::abs(ma[k]));
    // robust level of the moving mean: its spread when nothing happens
    const std::vector<double> full(ma.begin() + long(W - 1), ma.end());
    if (threshold <= 0) d.threshold = std::max(d.threshold, 8.0 * mad_sigma(full));
  }
  d.threshold = threshold > 0 ? threshold : std::max(d.threshold, floor);
  for (std::size_t k = 0; k < n; ++k) {
    d.peak = std::max(d.peak, mag[k]);
    if (mag[k] > d.threshold) {
      const double ts = t[k >= W ? k - W + 1 : 0];
      if (!d.window) d.window = std::array<double, 2>{ts, t[k]};
      (*d.window)[1] = t[k];
    }
  }
  d.detected = d.window.has_value();
  return d;
}

LogReport log_header(const Log& log, const LogContext& ctx) {
  LogReport r;
  r.source = log.source;
  r.samples = log.rows;
  r.duration = log.t(log.rows - 1) - log.t(0);
  r.dt = ctx.dt[0];
  r.model_source = ctx.source;
  r.omega = ctx.omega_nominal;
  return r;
}

PushDetection log_push(const Log& log, const LogContext& ctx, const std::vector<double>* raw,
                       const CommonOptions& opt, std::string& what) {
  std::vector<double> t(log[Sig::time]);
  if (raw) {
    what = "raw F_ext (24)";
    return detect_push(t, *raw, 3, opt.push_threshold, 1.0);
  }
  if (log.usable(Sig::fext_x) && log.usable(Sig::fext_y)) {
    std::vector<double> s(2 * log.rows);
    for (std::size_t k = 0; k < log.rows; ++k) s[2 * k] = log[Sig::fext_x][k], s[2 * k + 1] = log[Sig::fext_y][k];
    what = "filtered F_ext";
    return detect_push(t, s, 2, opt.push_threshold, 1.0);
  }
  std::vector<double> s(2 * log.rows);
  const auto& px = log[Sig::pdis_x];
  const auto& py = log[Sig::pdis_y];
  const double scale = ctx.mass * ctx.gravity / ctx.height[0];  // N per m of p_dis for a horizontal push: M g / h
  for (std::size_t k = 0; k < log.rows; ++k) s[2 * k] = px[k] * scale, s[2 * k + 1] = py[k] * scale;
  what = "p_dis (as M g / h p_dis)";
  return detect_push(t, s, 2, opt.push_threshold > 0 ? opt.push_threshold : 0, 1.0);
}

void fill_push(LogReport& r, const PushDetection& p) {
  r.push_detected = p.detected;
  r.push_window = p.window;
  r.push_peak = p.peak;
  r.push_threshold = p.threshold;
}

// The signal of log_push is a force in N in every case.
LogReport log_report(const Log& log, const LogContext& ctx, const std::vector<double>* raw, const CommonOptions& opt,
                     std::vector<std::string>& notes, bool& any_push) {
  LogReport r = log_header(log, ctx);
  std::string what;
  const PushDetection pd = log_push(log, ctx, raw, opt, what);
  fill_push(r, pd);
  if (pd.detected) {
    any_push = true;
  } else {
    std::ostringstream n;
    n << log.source << ": no push detected in the " << what << " (peak of the 50 ms mean " << pd.peak
      << " N <= threshold " << pd.threshold << " N)";
    notes.push_back(n.str());
  }
  return r;
}

Window window_of(const Log& log, const CommonOptions& opt) {
  const auto& t = log[Sig::time];
  Window w{0, log.rows};
  while (w.begin < log.rows && t[w.begin] < opt.window_begin) ++w.begin;
  while (w.end > w.begin && t[w.end - 1] > opt.window_end) --w.end;
  if (w.end - w.begin < 3)
    throw InputError(log.source + ": fewer than 3 samples in the window [" + std::to_string(opt.window_begin) + ", " +
                     std::to_string(opt.window_end) + "] s");
  return w;
}

std::vector<PdisRow> pdis_rows(const Log& log, const LogContext& ctx, const std::string& who) {
  const auto& icx = log.require(Sig::ideal_com_x, who + " (r = x_B - x_zmp of (26)-(27))");
  const auto& icy = log.require(Sig::ideal_com_y, who + " (r = x_B - x_zmp of (26)-(27))");
  const auto& izx = log.require(Sig::ideal_zmp_x, who + " (r = x_B - x_zmp of (26)-(27))");
  const auto& izy = log.require(Sig::ideal_zmp_y, who + " (r = x_B - x_zmp of (26)-(27))");
  std::vector<PdisRow> r(log.rows);
  for (std::size_t k = 0; k < log.rows; ++k)
    r[k] = PdisRow::make(ctx.height[k], icx[k] - izx[k], icy[k] - izy[k], ctx.mass, ctx.gravity);
  // At a re-plan tick the controller estimated p_F before re-planning, with the ideal
  // state of the plan it was following, and logged the re-planned one: r of that tick is
  // the previous plan's, extrapolated from the two ticks before (error O(dt^2) of r).
  const auto& t = log[Sig::time];
  for (double tr : log.replan_times) {
    const auto at = std::lower_bound(t.begin(), t.end(), tr - 0.5 * ctx.dt[0]);
    const std::size_t k = std::size_t(at - t.begin());
    if (k < 2 || k >= log.rows || std::abs(t[k] - tr) > 0.5 * ctx.dt[0]) continue;
    const double rx = 2 * (icx[k - 1] - izx[k - 1]) - (icx[k - 2] - izx[k - 2]);
    const double ry = 2 * (icy[k - 1] - izy[k - 1]) - (icy[k - 2] - izy[k - 2]);
    r[k] = PdisRow::make(ctx.height[k], rx, ry, ctx.mass, ctx.gravity);
  }
  return r;
}

bool sensors_usable(const Log& log) {
  for (Sig s : {Sig::rf_fx, Sig::rf_fy, Sig::rf_fz, Sig::lf_fx, Sig::lf_fy, Sig::lf_fz, Sig::imu_ax, Sig::imu_ay, Sig::imu_az})
    if (!log.usable(s)) return false;
  return true;
}

void disturbance(const Log& log, const std::string& who, std::vector<double>& xd, std::vector<double>& vd) {
  const std::size_t n = log.rows;
  xd.resize(2 * n);
  vd.resize(2 * n);
  const Sig X[2] = {Sig::xdis_x, Sig::xdis_y}, V[2] = {Sig::xdotdis_x, Sig::xdotdis_y};
  const Sig C[2] = {Sig::com_x, Sig::com_y}, CV[2] = {Sig::com_vx, Sig::com_vy};
  const Sig I[2] = {Sig::ideal_com_x, Sig::ideal_com_y}, IV[2] = {Sig::ideal_com_vx, Sig::ideal_com_vy};
  // x_dis (or xdot_dis) of axis a: the mapped column, else COG (velocity) minus the ideal one
  auto one_axis = [&](std::vector<double>& out, int a, Sig direct, Sig actual, Sig ideal, const char* name,
                      const char* what, const char* hint) {
    if (log.has(direct)) {
      const auto& x = log.require(direct, who);
      for (std::size_t k = 0; k < n; ++k) out[2 * k + std::size_t(a)] = x[k];
      return;
    }
    const auto& x = log.require(actual, who + " (" + name + " = " + what + "; or map " + hint + ")");
    const auto& i = log.require(ideal, who + " (" + name + " = " + what + ")");
    for (std::size_t k = 0; k < n; ++k) out[2 * k + std::size_t(a)] = x[k] - i[k];
  };
  for (int a = 0; a < 2; ++a) {
    one_axis(xd, a, X[a], C[a], I[a], "x_dis", "COG - ideal COG", "xdis_*");
    one_axis(vd, a, V[a], CV[a], IV[a], "xdot_dis", "COG velocity - ideal", "xdotdis_*");
  }
}

}  // namespace gaitkit::fit
