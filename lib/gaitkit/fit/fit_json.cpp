#include "gaitkit/fit/fit_json.h"

#include <cmath>

#include "gaitkit/io/csv.h"

namespace gaitkit::fit {

namespace {

io::Json num_or_null(double v) { return std::isfinite(v) ? io::Json(v) : io::Json(nullptr); }

const Estimate* find(const FitResult& r, const std::string& name) {
  for (const auto& e : r.parameters)
    if (e.name == name) return &e;
  return nullptr;
}

io::Json estimate(double value, double std, bool ok) {
  return {{"value", ok ? num_or_null(value) : io::Json(nullptr)}, {"std", ok ? num_or_null(std) : io::Json(nullptr)}};
}

}  // namespace

io::Json fit_to_json(const FitResult& r, const FitOptions& opt) {
  io::Json j;
  j["schema"] = "gaitkit.fit/1";
  j["problem"] = to_string(r.problem);
  io::Json ident = io::Json::object();
  for (const auto& e : r.parameters) ident[e.name] = e.identifiable;
  if (r.problem != ProblemKind::Poles) {
    const Estimate* e = find(r, "lpf_cutoff_radps");
    j["lpf_cutoff_radps"] = estimate(e->value, e->std, e->identifiable);
  }
  if (r.delay_samples) {
    io::Json d = estimate(*r.delay_samples * r.delay_dt, NAN, r.delay_identifiable);
    d["samples"] = r.delay_identifiable ? io::Json(*r.delay_samples) : io::Json(nullptr);
    d["std"] = nullptr;  // a whole number of samples, chosen by scan
    j["delay_s"] = d;
    ident["delay_s"] = r.delay_identifiable;
  }
  if (r.problem != ProblemKind::Lpf) {
    io::Json poles = io::Json::array();
    // identifiability of each sorted pole
    std::vector<bool> ok(r.poles.size(), false);
    if (r.shape == PoleShape::Real) {
      // sorted poles <-> pole1..3 (already in ascending order)
      for (std::size_t i = 0; i < r.poles.size(); ++i) {
        const Estimate* e = find(r, "pole" + std::to_string(i + 1));
        ok[i] = e && e->identifiable;
      }
    } else {
      const Estimate* re = find(r, "pole_pair_re");
      const Estimate* im = find(r, "pole_pair_im");
      const Estimate* c = find(r, "pole_real");
      for (std::size_t i = 0; i < r.poles.size(); ++i)
        ok[i] = r.poles[i].im == 0 ? c->identifiable : re->identifiable && im->identifiable;
    }
    for (std::size_t i = 0; i < r.poles.size(); ++i) {
      const Pole& p = r.poles[i];
      if (p.im == 0) {
        poles.push_back(estimate(p.re, p.std_re, ok[i]));
      } else {
        poles.push_back({{"value", ok[i] ? io::Json{{"re", p.re}, {"im", p.im}} : io::Json(nullptr)},
                         {"std", ok[i] ? io::Json{{"re", num_or_null(p.std_re)}, {"im", num_or_null(p.std_im)}}
                                       : io::Json(nullptr)}});
      }
    }
    j["poles"] = poles;
    j["pole_shape"] = r.shape == PoleShape::Real ? "real" : "complex-pair";
    j["gains"] = r.poles_identifiable ? io::Json{{"k1", r.gains[0]}, {"k2", r.gains[1]}, {"k3", r.gains[2]}}
                                      : io::Json(nullptr);
  }
  j["identifiable"] = ident;
  io::Json m = io::Json::array();
  for (long a = 0; a < r.correlation.rows(); ++a) {
    io::Json row = io::Json::array();
    for (long b = 0; b < r.correlation.cols(); ++b) row.push_back(num_or_null(r.correlation(a, b)));
    m.push_back(row);
  }
  j["correlation"] = {{"parameters", r.correlation_names}, {"matrix", m}};
  j["cost"] = r.cost;
  j["iterations"] = r.iterations;
  j["total_iterations"] = r.total_iterations;
  j["converged"] = r.converged;
  j["termination"] = {{"type", r.termination}, {"message", r.message}};
  j["residuals"] = r.residuals;
  j["sigma_scale"] = num_or_null(r.sigma_scale);
  j["residual_autocorrelation"] = num_or_null(r.residual_autocorrelation);
  j["std_inflation"] = num_or_null(r.std_inflation);
  if (!r.block_bootstrap_ratio.empty()) {
    io::Json ratio = io::Json::object();
    for (std::size_t p = 0; p < r.parameters.size() && p < r.block_bootstrap_ratio.size(); ++p)
      ratio[r.parameters[p].name] = num_or_null(r.block_bootstrap_ratio[p]);
    j["block_bootstrap"] = {{"block_s", r.block_bootstrap_s}, {"std_ratio", ratio}};
  }
  if (!r.profile_ratio.empty()) {
    io::Json ratio = io::Json::object();
    for (std::size_t p = 0; p < r.parameters.size() && p < r.profile_ratio.size(); ++p)
      ratio[r.parameters[p].name] = num_or_null(r.profile_ratio[p]);
    j["profile"] = {{"sigmas", r.profile_sigmas}, {"std_ratio", ratio}};
  }
  if (r.effective_blocks > 0) j["effective_blocks"] = r.effective_blocks;
  if (r.consistency_dof > 0)
    j["between_logs"] = {{"chi2", r.consistency_chi2}, {"dof", r.consistency_dof}, {"std_scale", r.consistency_scale}};
  if (!r.window_split_z.empty()) {
    io::Json z = io::Json::object();
    for (std::size_t p = 0; p < r.parameters.size() && p < r.window_split_z.size(); ++p)
      z[r.parameters[p].name] = num_or_null(r.window_split_z[p]);
    j["window_split_z"] = z;
  }
  j["start_costs"] = r.start_costs;
  j["loss"] = {{"type", to_string(r.loss)}, {"scale", r.loss.scale}};
  if (r.problem == ProblemKind::Joint) j["mode"] = r.joint_mode;
  io::Json chans = io::Json::array();
  for (const auto& c : r.channels) chans.push_back(c.name);
  j["channels"] = chans;
  io::Json logs = io::Json::array();
  for (const auto& l : r.logs) {
    io::Json rms = io::Json::object(), scale = io::Json::object();
    for (std::size_t c = 0; c < r.channels.size(); ++c) {
      if (c < l.residual_rms.size()) rms[r.channels[c].name] = num_or_null(l.residual_rms[c]);
      if (c < l.residual_scale.size()) scale[r.channels[c].name] = num_or_null(l.residual_scale[c]);
    }
    logs.push_back({{"file", l.source},
                    {"samples", l.samples},
                    {"fitted_samples", l.fitted_samples},
                    {"duration_s", l.duration},
                    {"dt_s", l.dt},
                    {"omega_radps", l.omega},
                    {"model", l.model_source},
                    {"push",
                     {{"detected", l.push_detected},
                      {"window_s", l.push_window ? io::Json{(*l.push_window)[0], (*l.push_window)[1]} : io::Json(nullptr)},
                      {"peak_n", l.push_peak},
                      {"threshold_n", l.push_threshold}}},
                    {"residual_rms", rms},
                    {"residual_scale", scale}});
  }
  j["logs"] = logs;
  j["notes"] = r.notes;
  j["options"] = {{"max_relative_std", opt.common.max_relative_std}, {"require_push", opt.feedback.require_push}};
  return j;
}

void write_residual_csv(const FitResult& r, io::OutputFile& out) {
  std::string header = "log,t_s";
  for (const auto& c : r.channels)
    header += "," + c.name + "_meas_" + c.unit + "," + c.name + "_fit_" + c.unit + "," + c.name + "_res_" + c.unit;
  io::CsvWriter w(out, header);
  const std::size_t C = r.channels.size();
  for (std::size_t li = 0; li < r.logs.size(); ++li) {
    const LogReport& l = r.logs[li];
    for (std::size_t k = 0; k < l.t.size(); ++k) {
      w.integer(long(li)).num(l.t[k]);
      for (std::size_t c = 0; c < C; ++c) {
        const double m = l.measured[k * C + c], f = l.fitted[k * C + c];
        w.num(m).num(f).num(f - m);
      }
      w.end_row();
    }
  }
  w.flush();
}

}  // namespace gaitkit::fit
