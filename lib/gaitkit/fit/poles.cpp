// The poles problem (equation error): the feedback state pd = p_cmd - p_ideal integrated
// by explicit Euler, (pd_{k+1} - pd_k) / dt = k1 x_dis + k2 xdot_dis + k3 (pd_k + p_dis)
// sample by sample, the gains (6)-(9) (ERRATA E1 sign) fitted as poles.
#include <Eigen/Dense>
#include <cmath>
#include <complex>

#include "gaitkit/control/feedback.h"
#include "gaitkit/fit/engine.h"
#include "gaitkit/fit/problems.h"

namespace gaitkit::fit {

namespace {

const std::string kWho = "poles";

// p_dis per tick (n x 2): logged, else (26)-(27) of the logged filtered F_ext.
std::vector<double> pdis_series(const Log& log, const LogContext& ctx) {
  std::vector<double> pf(2 * log.rows);
  if (log.has(Sig::pdis_x) || log.has(Sig::pdis_y)) {
    const auto& px = log.require(Sig::pdis_x, kWho);
    const auto& py = log.require(Sig::pdis_y, kWho);
    for (std::size_t k = 0; k < log.rows; ++k) pf[2 * k] = px[k], pf[2 * k + 1] = py[k];
    return pf;
  }
  const auto& fx = log.require(Sig::fext_x, kWho + " (p_dis, or the filtered F_ext to compute it by (26)-(27))");
  const auto& fy = log.require(Sig::fext_y, kWho + " (p_dis from the filtered F_ext)");
  const std::vector<PdisRow> rows = pdis_rows(log, ctx, kWho + " (p_dis from the filtered F_ext)");
  const bool z = log.has(Sig::fext_z);
  for (std::size_t k = 0; k < log.rows; ++k) {
    const double fz = z ? log.require(Sig::fext_z, kWho)[k] : 0.0;
    pf[2 * k] = rows[k].cx * fx[k] + rows[k].cxz * fz;
    pf[2 * k + 1] = rows[k].cy * fy[k] + rows[k].cyz * fz;
  }
  return pf;
}

/// The normal equations of the gains, summed over the logs (the linear start).
struct GainNormalEquations {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
};

// One log's regressors and measured u_k; returns its gain model.
GainModel add_log(const Log& log, const LogContext& ctx, const Window& win, const FeedbackOptions& opt,
                  GainNormalEquations& ne, Setup<3>& s) {
  const auto& zc_x = log.require(Sig::zmp_cmd_x, kWho + " (the feedback state p_cmd - p_ideal)");
  const auto& zc_y = log.require(Sig::zmp_cmd_y, kWho + " (the feedback state p_cmd - p_ideal)");
  const auto& iz_x = log.require(Sig::ideal_zmp_x, kWho + " (the feedback state p_cmd - p_ideal)");
  const auto& iz_y = log.require(Sig::ideal_zmp_y, kWho + " (the feedback state p_cmd - p_ideal)");
  std::vector<double> xd, vd;
  disturbance(log, kWho, xd, vd);
  const std::vector<double> pf = pdis_series(log, ctx);
  PolesModel m;
  m.gain = make_gain_model(ctx.omega_nominal, ctx.dt[0], opt.sampled_gains);
  std::vector<double> meas, times;
  // tick k: u_k from (pd_{k+1} - pd_k) / dt (command before the update) or
  // (pd_k - pd_{k-1}) / dt (after it, the regressor then holds pd_{k-1})
  const bool before = opt.cmd_before_update;
  const std::size_t k0 = before ? win.begin : std::max<std::size_t>(1, win.begin);
  const std::size_t k1 = before ? std::min(win.end, log.rows - 1) : win.end;
  for (std::size_t k = k0; k < k1; ++k) {
    const std::size_t ka = before ? k : k - 1, kb = before ? k + 1 : k;  // pd_ka -> pd_kb
    const double pa[2] = {zc_x[ka] - iz_x[ka], zc_y[ka] - iz_y[ka]};
    const double pb[2] = {zc_x[kb] - iz_x[kb], zc_y[kb] - iz_y[kb]};
    for (int a = 0; a < 2; ++a) {
      const std::size_t j = 2 * k + std::size_t(a);
      const Eigen::Vector3d phi(xd[j], vd[j], pa[a] + pf[j]);
      m.phi.insert(m.phi.end(), {phi(0), phi(1), phi(2)});
      const double u = (pb[a] - pa[a]) / ctx.dt[kb];
      meas.push_back(u);
      ne.A += phi * phi.transpose();
      ne.b += phi * u;
    }
    times.push_back(log.t(k));
  }
  m.n = meas.size() / 2;
  const GainModel gain = m.gain;
  add_trajectory<3>(s, std::move(m), std::move(meas), 2, std::move(times));
  return gain;
}

// Linear least squares for the gains, as poles: the guess of the starts (empty when the
// gains have no stable poles).
std::vector<std::complex<double>> linear_guess(const GainNormalEquations& ne, const GainModel& gain, bool sampled) {
  const Eigen::Vector3d k = ne.A.ldlt().solve(ne.b);
  if (!k.allFinite()) return {};
  const control::FeedbackGains kg{k(0), k(1), k(2)};
  const control::Poles p = sampled ? control::poles_for_sampled_gains(kg, gain.omega, gain.dt)
                                   : control::poles_for_gains(kg, gain.omega);
  for (const auto& z : p)
    if (!(z.real() < 0 && std::isfinite(z.real()))) return {};
  return {p.begin(), p.end()};
}

}  // namespace

FitResult fit_poles(const std::vector<Log>& logs, const CommonOptions& common, const FeedbackOptions& opt) {
  FitResult res;
  res.problem = ProblemKind::Poles;
  res.channels = {{"u_x", "mps"}, {"u_y", "mps"}};
  Setup<3> s;
  std::vector<GainModel> gains;
  bool any_push = false;
  GainNormalEquations ne;
  for (const Log& log : logs) {
    const LogContext ctx = log_context(log, kWho);
    const Window win = window_of(log, common);
    gains.push_back(add_log(log, ctx, win, opt, ne, s));
    std::vector<double> raw;
    if (sensors_usable(log)) raw = raw_external_force(log, ctx, kWho);
    res.logs.push_back(log_report(log, ctx, raw.empty() ? nullptr : &raw, common, res.notes, any_push));
  }
  const bool excited = any_push || !opt.require_push;
  if (!excited) res.notes.push_back("poles: no push in any log: the disturbance feedback is not excited, the poles are not identified");
  const GainModel& g0 = gains.front();
  s.starts = with_poles<3>({0, 0, 0}, 0, pole_starts(linear_guess(ne, g0, opt.sampled_gains), g0.omega, opt.shape));
  // |pole| <= 0.5 / dt: beyond, the explicit-Euler feedback update of the controller
  // (pd += u dt with k3 = a + b + c) is no longer a stable discretisation
  const double pmax = std::log(0.5 / res.logs.front().dt);
  s.bounds = {{std::log(1e-3), std::log(1e-3), std::log(1e-3)}, {pmax, pmax, pmax}};
  s.max_starts = 4;
  s.layout.poles = 0;
  s.layout.poles_excited = excited;
  s.layout.gain = g0;
  shape_all_as<3, PolesModel>(s);
  res.loss = common.loss;
  Outcome<3> o = run_stages<3>(s, common, res.logs, "poles");
  finish<3>(res, o, s, common);
  return res;
}

}  // namespace gaitkit::fit
