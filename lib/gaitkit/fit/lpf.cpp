// The lpf problem: g_LPF of (25), ERRATA E10 (and optionally a pure delay), by output
// error from the raw F_ext (24) rebuilt from the sensors to the logged filtered estimate
// (F_ext, or its ZMP equivalent p_dis (26)-(27), ERRATA E11).
#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "gaitkit/fit/engine.h"
#include "gaitkit/fit/problems.h"

namespace gaitkit::fit {

namespace {

struct LpfLogData {
  LogContext ctx;
  std::vector<double> raw;
  LpfModel::Target target;
  std::vector<int> channels;
  std::vector<PdisRow> pdis;
  Window win;
};

// The target columns of one log (auto: F_ext when logged, else p_dis).
void resolve_target(const Log& log, LpfTarget tg, LpfLogData& d) {
  const bool fext = log.has(Sig::fext_x) || log.has(Sig::fext_y);
  const bool pdis = log.has(Sig::pdis_x) || log.has(Sig::pdis_y);
  if (tg == LpfTarget::Auto) {
    if (!fext && !pdis)
      throw InputError(log.source + ": the lpf problem needs a logged filtered estimate: columns '" +
                       log.column[int(Sig::fext_x)] + "', '" + log.column[int(Sig::fext_y)] + "' (F_ext) or '" +
                       log.column[int(Sig::pdis_x)] + "', '" + log.column[int(Sig::pdis_y)] + "' (p_dis) are missing");
    tg = fext ? LpfTarget::Fext : LpfTarget::Pdis;
  }
  if (tg == LpfTarget::Fext) {
    d.target = LpfModel::Target::Fext;
    log.require(Sig::fext_x, "lpf, F_ext target");
    log.require(Sig::fext_y, "lpf, F_ext target");
    d.channels = {0, 1};
    if (log.has(Sig::fext_z)) {
      log.require(Sig::fext_z, "lpf, F_ext target");
      d.channels.push_back(2);
    }
  } else {
    d.target = LpfModel::Target::Pdis;
    log.require(Sig::pdis_x, "lpf, p_dis target");
    log.require(Sig::pdis_y, "lpf, p_dis target");
    d.pdis = pdis_rows(log, d.ctx, "lpf, p_dis target");
    d.channels = {0, 1};
  }
}

// One log's data and report; false (with a note) when its raw force is flat.
bool prepare(const Log& log, const CommonOptions& common, const LpfOptions& opt, LpfLogData& d, FitResult& res) {
  d.ctx = log_context(log, "lpf");
  d.raw = raw_external_force(log, d.ctx, "lpf");
  d.win = window_of(log, common);
  resolve_target(log, opt.target, d);
  LogReport r = log_header(log, d.ctx);
  std::string what;
  fill_push(r, log_push(log, d.ctx, &d.raw, common, what));
  res.logs.push_back(r);
  // excitation of the filter: the raw force must not be flat
  double rms = 0;
  for (std::size_t k = d.win.begin; k < d.win.end; ++k)
    for (int c : d.channels) rms += d.raw[3 * k + std::size_t(c)] * d.raw[3 * k + std::size_t(c)];
  rms = std::sqrt(rms / double((d.win.end - d.win.begin) * d.channels.size()));
  if (rms > opt.flat_force) return true;
  std::ostringstream n;
  n << log.source << ": the raw F_ext (24) is flat (RMS " << rms << " N <= " << opt.flat_force
    << " N): no push and no sensor noise, nothing identifies the filter";
  res.notes.push_back(n.str());
  return false;
}

LpfModel lpf_model(const Log& log, const LpfLogData& d, int delay) {
  LpfModel m;
  m.target = d.target;
  m.channels = d.channels;
  const std::size_t b = d.win.begin;
  m.n = d.win.end - b;
  m.u.assign(d.raw.begin() + long(3 * b), d.raw.begin() + long(3 * d.win.end));
  m.dt.assign(d.ctx.dt.begin() + long(b), d.ctx.dt.begin() + long(d.win.end));
  m.delay = delay;
  m.first = std::size_t(delay) + 1;
  const std::size_t s0 = b + std::size_t(delay);  // state sample
  if (d.target == LpfModel::Target::Fext) {
    m.y0 = {log[Sig::fext_x][s0], log[Sig::fext_y][s0], log.usable(Sig::fext_z) ? log[Sig::fext_z][s0] : 0.0};
  } else {
    m.pdis.assign(d.pdis.begin() + long(b), d.pdis.begin() + long(d.win.end));
    m.y0 = {log[Sig::pdis_x][s0] / d.pdis[s0].cx, log[Sig::pdis_y][s0] / d.pdis[s0].cy, 0.0};
  }
  return m;
}

std::vector<double> lpf_measured(const Log& log, const LpfLogData& d, const LpfModel& m) {
  std::vector<double> meas;
  meas.reserve(m.size());
  const Sig fs[3] = {Sig::fext_x, Sig::fext_y, Sig::fext_z};
  const Sig ps[2] = {Sig::pdis_x, Sig::pdis_y};
  for (std::size_t k = m.first; k < m.n; ++k)
    for (int c : m.channels) meas.push_back(d.target == LpfModel::Target::Fext ? log[fs[c]][d.win.begin + k] : log[ps[c]][d.win.begin + k]);
  return meas;
}

/// Equation-error estimate of the filter gain a for a delay (closed form), and its SSE.
std::pair<double, double> lpf_equation_error(const std::vector<Log>& logs, const std::vector<LpfLogData>& data, int d) {
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < logs.size(); ++i) {
    const LpfModel m = lpf_model(logs[i], data[i], d);
    const std::vector<double> meas = lpf_measured(logs[i], data[i], m);
    const std::size_t C = m.channels.size();
    for (std::size_t k = m.first + 1; k < m.n; ++k) {
      const double* uk = &m.u[3 * (k - std::size_t(d))];
      for (std::size_t c = 0; c < C; ++c) {
        const double y = meas[(k - m.first) * C + c], yp = meas[(k - m.first - 1) * C + c];
        double uc;
        const int ch = m.channels[c];
        if (m.target == LpfModel::Target::Fext) uc = uk[ch];
        else uc = ch == 0 ? m.pdis[k].cx * uk[0] + m.pdis[k].cxz * uk[2] : m.pdis[k].cy * uk[1] + m.pdis[k].cyz * uk[2];
        const double phi = uc - yp, dy = y - yp;
        sxy += phi * dy, sxx += phi * phi, syy += dy * dy;
      }
    }
  }
  const double a = sxx > 0 ? sxy / sxx : 0.5;
  return {a, std::max(0.0, syy - a * sxy)};
}

double g_of_gain(double a, double dt) { return -std::log1p(-std::clamp(a, 1e-9, 1 - 1e-9)) / dt; }

// The delays fitted: 0, or the best of the integer scan 0..max_delay by equation error and
// its neighbours (refined by output error).
std::vector<int> delays_to_fit(const std::vector<Log>& logs, const std::vector<LpfLogData>& data, const LpfOptions& opt,
                               double dt0) {
  if (!opt.fit_delay) return {0};
  const int D = int(std::llround(opt.max_delay / dt0));
  std::vector<std::pair<double, int>> scan;
  for (int d = 0; d <= D; ++d) scan.push_back({lpf_equation_error(logs, data, d).second, d});
  const int best = std::min_element(scan.begin(), scan.end())->second;
  std::vector<int> delays;
  for (int d = std::max(0, best - 1); d <= std::min(D, best + 1); ++d) delays.push_back(d);
  return delays;
}

std::unique_ptr<Setup<1>> lpf_setup(const std::vector<Log>& logs, const std::vector<LpfLogData>& data, int d,
                                    double dt0, bool excited) {
  const double glo = 1e-3, ghi = 50.0 / dt0;
  auto s = std::make_unique<Setup<1>>();
  s->bounds = {{std::log(glo)}, {std::log(ghi)}};
  s->layout.lpf = 0;
  s->layout.lpf_excited = excited;
  for (std::size_t i = 0; i < logs.size(); ++i) {
    LpfModel m = lpf_model(logs[i], data[i], d);
    std::vector<double> meas = lpf_measured(logs[i], data[i], m), times;
    for (std::size_t k = m.first; k < m.n; ++k) times.push_back(logs[i].t(data[i].win.begin + k));
    const int channels = int(m.channels.size());
    add_trajectory<1>(*s, std::move(m), std::move(meas), channels, std::move(times));
  }
  const double g_ls = g_of_gain(lpf_equation_error(logs, data, d).first, dt0);
  for (double g : {g_ls, 5.0, 50.0}) s->starts.push_back({{std::log(std::clamp(g, glo, ghi))}, PoleShape::Real});
  s->max_starts = 2;
  return s;
}

struct Candidate {
  int delay;
  double cost_per_residual;
};

// The delay is identified when both neighbours are clearly worse (likelihood ratio > 10).
void identify_delay(FitResult& res, const std::vector<Candidate>& cands, double best_cpr, std::size_t residuals,
                    bool excited) {
  const double N = double(residuals);
  const double s2 = 2 * best_cpr * N / std::max(1.0, N - 1);
  res.delay_identifiable = excited;
  for (const auto& c : cands)
    if (c.delay != *res.delay_samples && !(N * (c.cost_per_residual - best_cpr) * 2 / s2 > 10))
      res.delay_identifiable = false;
  if (cands.size() < 2) res.delay_identifiable = false;
  if (!res.delay_identifiable)
    res.notes.push_back("delay_s: neighbouring delays fit about as well (likelihood ratio <= 10): not identified");
}

}  // namespace

FitResult fit_lpf(const std::vector<Log>& logs, const CommonOptions& common, const LpfOptions& opt) {
  FitResult res;
  res.problem = ProblemKind::Lpf;
  std::vector<LpfLogData> data(logs.size());
  bool excited = false;
  for (std::size_t i = 0; i < logs.size(); ++i)
    if (prepare(logs[i], common, opt, data[i], res)) excited = true;
  const double dt0 = data[0].ctx.dt[0];
  const bool fext_target = data[0].target == LpfModel::Target::Fext;
  for (int c : data[0].channels)
    res.channels.push_back({std::string(fext_target ? "fext_" : "pdis_") + "xyz"[c], fext_target ? "n" : "m"});
  for (const auto& d : data)
    if (d.target != data[0].target || d.channels != data[0].channels)
      throw InputError(logs[std::size_t(&d - data.data())].source + ": every log of one lpf fit needs the same target columns as " + logs[0].source);

  // delay: scan integer delays by equation error, refine the best three by output error
  std::vector<Candidate> cands;
  std::unique_ptr<Setup<1>> best_setup;
  Outcome<1> best_out;
  double best_cpr = INFINITY;
  for (int d : delays_to_fit(logs, data, opt, dt0)) {
    std::unique_ptr<Setup<1>> s = lpf_setup(logs, data, d, dt0, excited);
    std::vector<LogReport> reports = res.logs;
    Outcome<1> o = run_stages<1>(*s, common, reports, "lpf (delay " + std::to_string(d) + ")");
    const double cpr = o.stage1_cost / double(o.final.residuals);
    cands.push_back({d, cpr});
    if (cpr < best_cpr) {
      best_cpr = cpr;
      best_out = std::move(o);
      best_setup = std::move(s);
      res.logs = reports;
      res.delay_samples = d;
    }
  }
  res.loss = common.loss;
  finish<1>(res, best_out, *best_setup, common);
  if (!opt.fit_delay) {
    res.delay_samples.reset();
  } else {
    res.delay_dt = dt0;
    identify_delay(res, cands, best_cpr, best_out.final.residuals, excited);
  }
  return res;
}

}  // namespace gaitkit::fit
