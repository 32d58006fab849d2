// The joint problem (output error): the estimator (24)-(25) and the feedback (6)-(9)
// (+ the LIPM, closed loop) simulated tick by tick from the logged sensors, (g_LPF, poles)
// fitted so that the simulated ZMP command / measured ZMP / COG matches the logs.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "gaitkit/fit/engine.h"
#include "gaitkit/fit/problems.h"

namespace gaitkit::fit {

namespace {

const std::string kWho = "joint";

JointTargets resolve_targets(const Log& log, const JointTargets& want) {
  if (want.any()) return want;
  JointTargets t;
  if (log.has(Sig::zmp_cmd_x) && log.has(Sig::zmp_cmd_y)) t.zmp_cmd = true;
  else if (log.has(Sig::zmp_x) && log.has(Sig::zmp_y)) t.zmp = true;
  else t.com = true;
  return t;
}

// Closed loop: the logged COG state (initial and, multiple shooting, every reset_every
// ticks), omega, the ideal ZMP slope and the LIPM step of the simulated plant.
void closed_loop_inputs(const Log& log, const LogContext& ctx, std::size_t b, double shooting, JointModel& m) {
  const std::size_t n = m.n;
  const auto& ivx = log.require(Sig::ideal_com_vx, kWho + ", COG target (x_dis of the simulated COG)");
  const auto& ivy = log.require(Sig::ideal_com_vy, kWho + ", COG target (x_dis of the simulated COG)");
  const auto& cx = log.require(Sig::com_x, kWho + ", COG target");
  const auto& cy = log.require(Sig::com_y, kWho + ", COG target");
  for (std::size_t k = 0; k < n; ++k) m.ideal_v[2 * k] = ivx[b + k], m.ideal_v[2 * k + 1] = ivy[b + k];
  const bool has_v = log.has(Sig::com_vx) && log.has(Sig::com_vy);
  double vx0, vy0;
  if (has_v) {
    vx0 = log.require(Sig::com_vx, kWho)[b];
    vy0 = log.require(Sig::com_vy, kWho)[b];
  } else {
    vx0 = (cx[b + 1] - cx[b]) / ctx.dt[b + 1];
    vy0 = (cy[b + 1] - cy[b]) / ctx.dt[b + 1];
  }
  m.com0 = {cx[b], cy[b], vx0, vy0};
  if (shooting > 0) {
    m.reset_every = std::max<std::size_t>(1, std::size_t(std::llround(shooting / ctx.dt[0])));
    m.com_log.resize(4 * n);
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t j = b + k, j1 = std::min(j + 1, log.rows - 1), j0 = j1 - 1;
      m.com_log[4 * k] = cx[j], m.com_log[4 * k + 1] = cy[j];
      m.com_log[4 * k + 2] = has_v ? log[Sig::com_vx][j] : (cx[j1] - cx[j0]) / ctx.dt[j1];
      m.com_log[4 * k + 3] = has_v ? log[Sig::com_vy][j] : (cy[j1] - cy[j0]) / ctx.dt[j1];
    }
  }
  m.omega.assign(ctx.omega.begin() + long(b), ctx.omega.begin() + long(b + n));
  m.ideal_pdot.assign(2 * n, 0.0);  // forward difference of the ideal ZMP
  for (std::size_t k = 0; k + 1 < n; ++k)
    for (int a = 0; a < 2; ++a)
      m.ideal_pdot[2 * k + std::size_t(a)] = (m.ideal_p[2 * (k + 1) + std::size_t(a)] - m.ideal_p[2 * k + std::size_t(a)]) / ctx.dt[b + k + 1];
  m.lipm_c.resize(n);
  m.lipm_s.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double h = k + 1 < n ? ctx.dt[b + k + 1] : ctx.dt[b + k];
    m.lipm_c[k] = std::cosh(m.omega[k] * h);
    m.lipm_s[k] = std::sinh(m.omega[k] * h);
  }
}

// Initial states when the model does not start with the controller: the filter state is
// the median raw force over the first 0.1 s and the feedback state the logged
// p_cmd - p_ideal just before (0 if not logged).
void initial_states(const Log& log, const LogContext& ctx, const std::vector<double>& raw, std::size_t b,
                    std::size_t end, JointModel& m) {
  const std::size_t k1 = std::min(end, b + std::max<std::size_t>(1, std::size_t(0.1 / ctx.dt[0])));
  for (int c = 0; c < 3; ++c) {
    std::vector<double> v;
    for (std::size_t k = b; k < k1; ++k) v.push_back(raw[3 * k + std::size_t(c)]);
    m.y0[std::size_t(c)] = median(v);
  }
  if (log.usable(Sig::zmp_cmd_x) && log.usable(Sig::zmp_cmd_y)) {
    const std::size_t k0 = b > 0 ? b - 1 : b;
    m.pd0 = {log[Sig::zmp_cmd_x][k0] - log[Sig::ideal_zmp_x][k0], log[Sig::zmp_cmd_y][k0] - log[Sig::ideal_zmp_y][k0]};
  }
}

// The measured values per tick from the first output tick: [ZMP x, y][, COG x, y].
std::vector<double> joint_measured(const Log& log, const JointTargets& tg, ZmpSource zmp_source, std::size_t b,
                                   const JointModel& m) {
  const std::vector<double>* zv[2] = {nullptr, nullptr};
  std::vector<double> zw[2];
  if (tg.zmp && zmp_source == ZmpSource::Wrenches) {
    const std::vector<double> z = measured_zmp(log, kWho + ", measured-ZMP target");
    for (int a = 0; a < 2; ++a) {
      zw[a].resize(log.rows);
      for (std::size_t k = 0; k < log.rows; ++k) zw[a][k] = z[2 * k + std::size_t(a)];
      zv[a] = &zw[a];
    }
  } else if (m.predict_zmp) {
    const Sig zs[2] = {tg.zmp_cmd ? Sig::zmp_cmd_x : Sig::zmp_x, tg.zmp_cmd ? Sig::zmp_cmd_y : Sig::zmp_y};
    for (int a = 0; a < 2; ++a)
      zv[a] = &log.require(zs[a], kWho + (tg.zmp_cmd ? ", ZMP-command target" : ", measured-ZMP target read from the log"));
  }
  const std::vector<double>* cv[2] = {nullptr, nullptr};
  if (m.predict_com)
    for (int a = 0; a < 2; ++a) cv[a] = &log.require(a ? Sig::com_y : Sig::com_x, kWho + ", COG target");
  std::vector<double> meas;
  meas.reserve(m.size());
  for (std::size_t k = m.out_begin; k < m.n; ++k) {
    if (m.predict_zmp) meas.insert(meas.end(), {(*zv[0])[b + k], (*zv[1])[b + k]});
    if (m.predict_com) meas.insert(meas.end(), {(*cv[0])[b + k], (*cv[1])[b + k]});
  }
  return meas;
}

JointModel joint_model(const Log& log, const LogContext& ctx, const JointTargets& tg, const std::vector<double>& raw,
                       const Window& w, const FeedbackOptions& fb, const JointOptions& opt) {
  JointModel m;
  m.closed_loop = tg.com;
  m.predict_com = tg.com;
  m.predict_zmp = tg.zmp_cmd || tg.zmp;
  m.zmp_lag = tg.zmp ? opt.zmp_lag : 0;
  m.mass = ctx.mass;
  m.gravity = ctx.gravity;
  m.gain = make_gain_model(ctx.omega_nominal, ctx.dt[0], fb.sampled_gains);
  m.cmd_before_update = fb.cmd_before_update;
  // Replay: the model runs from the first sample of the log (the controller's state is
  // best known there; the replayed controller does not depend on the plant) to the end of
  // the window. Closed loop: it starts at the window with the logged COG state (before
  // it the plant may have done what the model does not know, e.g. a saturated ZMP).
  // Residuals are formed inside the window only and, when the simulation does not start
  // with the controller (t = 0), not in its first 0.25 s (burn-in of the guessed filter
  // and feedback states).
  const std::size_t b = m.closed_loop ? w.begin : 0, n = w.end - b;
  const bool starts_with_controller = b == 0 && std::abs(log.t(0)) < 0.5 * ctx.dt[0];
  m.n = n;
  m.out_begin = w.begin - b;
  if (!starts_with_controller)
    while (m.out_begin < n && log.t(b + m.out_begin) < log.t(b) + 0.25) ++m.out_begin;
  if (n - m.out_begin < 3)
    throw InputError(log.source + ": fewer than 3 samples to fit after the 0.25 s burn-in of the initial state");
  m.u.assign(raw.begin() + long(3 * b), raw.begin() + long(3 * w.end));
  m.dt.assign(ctx.dt.begin() + long(b), ctx.dt.begin() + long(w.end));
  const std::vector<PdisRow> rows = pdis_rows(log, ctx, kWho);
  m.pdis.assign(rows.begin() + long(b), rows.begin() + long(w.end));
  const auto& icx = log.require(Sig::ideal_com_x, kWho);
  const auto& icy = log.require(Sig::ideal_com_y, kWho);
  const auto& izx = log.require(Sig::ideal_zmp_x, kWho + " (p_cmd = p_ideal + pd)");
  const auto& izy = log.require(Sig::ideal_zmp_y, kWho + " (p_cmd = p_ideal + pd)");
  m.ideal_x.resize(2 * n);
  m.ideal_p.resize(2 * n);
  m.ideal_v.assign(2 * n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    m.ideal_x[2 * k] = icx[b + k], m.ideal_x[2 * k + 1] = icy[b + k];
    m.ideal_p[2 * k] = izx[b + k], m.ideal_p[2 * k + 1] = izy[b + k];
  }
  if (m.closed_loop) {
    closed_loop_inputs(log, ctx, b, opt.shooting, m);
  } else {
    std::vector<double> xd, vd;
    disturbance(log, kWho, xd, vd);
    m.xdis.assign(xd.begin() + long(2 * b), xd.begin() + long(2 * w.end));
    m.vdis.assign(vd.begin() + long(2 * b), vd.begin() + long(2 * w.end));
  }
  if (!starts_with_controller) initial_states(log, ctx, raw, b, w.end, m);
  m.zmp_realised = tg.zmp;
  if (tg.zmp || tg.com) {  // what the robot realised: the command saturated to its support
    SupportTrack st = support_track(log);
    if (!st.polygons.empty()) {
      m.support = std::move(st.polygons);
      m.support_of.assign(st.of_tick.begin() + long(b), st.of_tick.begin() + long(w.end));
    }
  }
  return m;
}

ZmpSource zmp_source_of(const Log& log, ZmpSource want) {
  if (want != ZmpSource::Auto) return want;
  return log.contact_walk() && log.has(Sig::rf_tx) ? ZmpSource::Wrenches : ZmpSource::Log;
}

void name_channels(FitResult& res, const JointTargets& tg) {
  if (tg.zmp_cmd || tg.zmp)
    res.channels.push_back({tg.zmp_cmd ? "zmp_cmd_x" : "zmp_x", "m"}), res.channels.push_back({tg.zmp_cmd ? "zmp_cmd_y" : "zmp_y", "m"});
  if (tg.com) res.channels.push_back({"com_x", "m"}), res.channels.push_back({"com_y", "m"});
  res.joint_mode = tg.com ? "closed-loop" : "replay";
  if (tg.com)
    res.notes.push_back("closed loop: the LIPM is driven by the commanded ZMP saturated to the support polygon and by the "
                        "raw force estimate (24); the COG residuals are autocorrelated");
}

// What the model knows of the contacts of a log (a note per log).
void note_contacts(const Log& log, const JointTargets& tg, const JointModel& m, std::vector<std::string>& notes,
                   std::vector<std::string>& warnings) {
  if (!(tg.zmp || tg.com)) return;
  if (m.support.empty()) {
    notes.push_back(log.source + ": no walk (or no robot): the saturation of the ZMP to the support polygon is not "
                    "modelled; fit a window where the command stays inside the soles (--time-window)");
    return;
  }
  if (log.executed_walk) {
    std::ostringstream o;
    o << log.source << ": realised ZMP = command saturated to the support of the executed walk (" << log.replan_times.size()
      << " re-plans)";
    notes.push_back(o.str());
  } else {
    notes.push_back(log.source + ": " + kNoExecutedWalk);
    warnings.push_back(notes.back());
  }
}

}  // namespace

FitResult fit_joint(const std::vector<Log>& logs, const CommonOptions& common, const FeedbackOptions& fb,
                    const JointOptions& opt) {
  FitResult res;
  res.problem = ProblemKind::Joint;
  Setup<4> s;
  std::vector<GainModel> gains;
  bool any_push = false;
  JointTargets first_targets;
  for (std::size_t i = 0; i < logs.size(); ++i) {
    const Log& log = logs[i];
    if (common.progress && logs.size() > 1)
      common.progress("joint: preparing log " + std::to_string(i + 1) + "/" + std::to_string(logs.size()));
    const LogContext ctx = log_context(log, kWho);
    const Window win = window_of(log, common);
    const std::vector<double> raw = raw_external_force(log, ctx, kWho);
    const JointTargets tg = resolve_targets(log, opt.targets);
    if (i == 0) first_targets = tg;
    else if (tg.zmp_cmd != first_targets.zmp_cmd || tg.zmp != first_targets.zmp || tg.com != first_targets.com)
      throw InputError(log.source + ": the logs of one joint fit must have the same targets (the logs' default "
                       "targets differ: choose the targets)");
    const ZmpSource zsrc = zmp_source_of(log, opt.zmp_source);
    if (tg.zmp) res.notes.push_back(log.source + ": measured ZMP " + (zsrc == ZmpSource::Wrenches ? (log.executed_walk ? "computed from the ankle wrenches with the contacts of the executed walk" : "computed from the ankle wrenches with the contacts of the given walk") : "read from the log"));
    JointModel m = joint_model(log, ctx, tg, raw, win, fb, opt);
    note_contacts(log, tg, m, res.notes, res.warnings);
    std::vector<double> meas = joint_measured(log, tg, zsrc, m.closed_loop ? win.begin : 0, m), times;
    for (std::size_t k = m.out_begin; k < m.n; ++k) times.push_back(log.t(k + (m.closed_loop ? win.begin : 0)));
    gains.push_back(m.gain);
    const int per = m.per_tick();
    add_trajectory<4>(s, std::move(m), std::move(meas), per, std::move(times));
    res.logs.push_back(log_report(log, ctx, &raw, common, res.notes, any_push));
  }
  name_channels(res, first_targets);
  const bool excited = any_push || !fb.require_push;
  if (!excited)
    res.notes.push_back("joint: no push in any log: neither the cut-off nor the poles are identified (use the lpf "
                        "problem for the cut-off when the filtered estimate is logged)");
  const double dt0 = res.logs.front().dt;
  const double pmax = std::log(0.5 / dt0);  // see fit_poles
  s.bounds = {{std::log(1e-2), std::log(1e-3), std::log(1e-3), std::log(1e-3)},
              {std::log(50.0 / dt0), pmax, pmax, pmax}};
  const std::vector<PoleStart> poles = pole_starts({}, gains.front().omega, fb.shape);
  for (double g : {3.0, 10.0, 30.0, 100.0})
    for (const auto& st : with_poles<4>({std::log(g), 0, 0, 0}, 1, poles)) s.starts.push_back(st);
  s.max_starts = 4;
  s.layout = {.lpf = 0, .poles = 1, .lpf_excited = excited, .poles_excited = excited, .gain = gains.front()};
  shape_all_as<4, JointModel>(s);
  // The force-to-command path k3 g / ((s + g)(s - k3)) is symmetric in g and the fastest
  // real pole (README: Limits): the mirrored basin, g <-> -pole, is always tried.
  s.mirror = [&s](const Start<4>& found) {
    Start<4> m = found;
    std::size_t fast = 1;
    if (found.shape == PoleShape::Real) {
      for (std::size_t i = 2; i < 4; ++i)
        if (found.theta[i] > found.theta[fast]) fast = i;
    } else {
      fast = 3;  // the real pole of a complex pair
    }
    std::swap(m.theta[0], m.theta[fast]);
    for (int p = 0; p < 4; ++p)
      m.theta[std::size_t(p)] = std::clamp(m.theta[std::size_t(p)], s.bounds.lo[std::size_t(p)], s.bounds.hi[std::size_t(p)]);
    return std::vector<Start<4>>{m};
  };
  res.loss = common.loss;
  Outcome<4> o = run_stages<4>(s, common, res.logs, "joint");
  finish<4>(res, o, s, common);
  return res;
}

JointModel make_joint_model(const Log& log, const LogContext& ctx, const JointTargets& targets,
                            const std::vector<double>& raw, const FitOptions& opt) {
  return joint_model(log, ctx, resolve_targets(log, targets), raw, Window{0, log.rows}, opt.feedback, opt.joint);
}

}  // namespace gaitkit::fit
