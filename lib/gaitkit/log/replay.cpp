#include "gaitkit/log/replay.h"

#include <cmath>
#include <complex>

#include "gaitkit/fit/signals.h"
#include "gaitkit/io/text.h"
#include "gaitkit/log/replay_plant.h"
#include "gaitkit/sim/summary.h"

namespace gaitkit::log {

namespace {

const char* const kWho = "gait-log replay";

// The poles of a sidecar (sim::poles_json): numbers, {"re", "im"}, "-inf" for the limit.
void read_poles(const io::Node& n, sim::SimConfig& cfg) {
  if (!n.is_array() || n.size() != 3) n.fail("expected three poles");
  control::Poles p;
  bool limit = false;
  for (std::size_t i = 0; i < 3; ++i) {
    const io::Node e = n[i];
    if (e.is_string()) {
      if (e.string() != "-inf") e.fail("expected a number, {\"re\", \"im\"} or \"-inf\"");
      limit = true;
    } else if (e.is_object()) {
      p[i] = {e["re"].number(), e["im"].number()};
    } else {
      p[i] = e.number();
    }
  }
  if (limit) {
    cfg.limit_poles = true;
    cfg.poles.reset();
  } else {
    cfg.poles = p;
  }
}

}  // namespace

ReplaySetup replay_setup(const fit::Log& log, const io::Document* sidecar, const ReplayOverrides& o) {
  ReplaySetup s;
  sim::SimConfig& c = s.cfg;
  c.dt = fit::time_steps(log[fit::Sig::time]).dt[0];
  for (const char* k : {"dt_s", "lpf_cutoff_radps", "poles", "strategy", "lock_s", "window", "max_deviation_m",
                        "replan_period_s", "shift_selector", "support_margin_m", "step_limits"})
    s.from[k] = "default";
  s.from["dt_s"] = "log rows";
  if (sidecar) {
    const io::Node root(*sidecar);
    if (root.has("dt_s")) c.dt = root["dt_s"].number(), s.from["dt_s"] = "sidecar";
    if (root.has("controller") && !root["controller"].is_null()) {
      const io::Node k = root["controller"];
      auto number = [&](const char* key, double& out) {
        if (k.has(key)) out = k[key].number(), s.from[key] = "sidecar";
      };
      number("lpf_cutoff_radps", c.lpf_cutoff);
      number("lock_s", c.lock);
      number("replan_period_s", c.replan_period);
      number("support_margin_m", c.support_margin);
      if (k.has("poles")) read_poles(k["poles"], c), s.from["poles"] = "sidecar";
      if (k.has("strategy")) {
        const io::Node st = k["strategy"];
        try {
          c.strategy = sim::strategy_from_string(st.string());
        } catch (const InputError& e) {
          st.fail(e.what());
        }
        s.from["strategy"] = "sidecar";
      }
      if (k.has("window")) {
        const double w = k["window"].number();
        if (w != std::floor(w) || w < 2 || w > 1000) k["window"].fail("expected an integer >= 2");
        c.window = int(w), s.from["window"] = "sidecar";
      }
      if (k.has("max_deviation_m")) {
        c.max_deviation = k["max_deviation_m"].is_null() ? std::nullopt : std::optional<double>(k["max_deviation_m"].number());
        s.from["max_deviation_m"] = "sidecar";
      }
      if (k.has("shift_selector")) c.shift_selector = k["shift_selector"].boolean(), s.from["shift_selector"] = "sidecar";
      // (a sidecar without the key is from before the limits: its runs had none)
      c.step_limits = k.has("step_limits") && k["step_limits"].boolean();
      s.from["step_limits"] = "sidecar";
    }
  }
  auto option = [&](const char* key, const auto& value, auto& target) {
    if (value) target = *value, s.from[key] = "option";
  };
  option("lpf_cutoff_radps", o.lpf_cutoff, c.lpf_cutoff);
  option("lock_s", o.lock, c.lock);
  option("support_margin_m", o.support_margin, c.support_margin);
  option("replan_period_s", o.replan_period, c.replan_period);
  option("strategy", o.strategy, c.strategy);
  option("window", o.window, c.window);
  if (o.max_deviation) c.max_deviation = *o.max_deviation, s.from["max_deviation_m"] = "option";
  if (o.poles) c.poles = *o.poles, c.limit_poles = false, s.from["poles"] = "option";
  if (o.limit_poles) c.limit_poles = true, c.poles.reset(), s.from["poles"] = "option";
  return s;
}

Replay replay_log(const fit::Log& log, const sim::SimConfig& cfg) {
  if (!log.walk || !log.robot)
    throw InputError(log.source + ": the replay needs the walk and the robot (no sidecar " + log.source +
                     ".meta.json with them): give --walk and --robot");
  const auto& t = log[fit::Sig::time];
  for (std::size_t k = 0; k < log.rows; ++k)
    if (std::abs(t[k] - double(k) * cfg.dt) > 1e-6 * cfg.dt + 1e-12 * std::abs(t[k])) {
      std::string msg = log.source + ": line " + std::to_string(log.line[k]) + ": t = " + io::format_number(t[k]) +
                        " s, expected " + io::format_number(double(k) * cfg.dt) + " s: the replay needs one row per "
                        "control period of " + io::format_number(cfg.dt) + " s from the walk's start (t = 0)";
      throw InputError(msg);
    }
  sim::ClosedLoop loop(*log.walk, *log.robot, cfg);
  ReplayPlant plant(log, kWho);
  Replay r;
  r.rows = log.rows;
  sim::RunOptions opt;
  opt.tick_limit = log.rows;
  opt.judge = false;  // the recorded motion goes on whatever the replay decides
  r.result = loop.run(plant, std::nullopt, [&](const sim::Tick& tk) { r.ticks.push_back(tk); }, opt);
  r.rows_replayed = r.ticks.size();
  const plan::Footsteps* before = &*log.walk;
  for (const ReplanRecord& rp : plant.replans()) {
    ReplayDecision d;
    d.row = rp.row;
    if (rp.row < r.ticks.size()) {
      const sim::Tick& tk = r.ticks[rp.row];
      d.t = tk.t, d.selector = tk.selector, d.alpha = tk.alpha;
    }
    for (std::size_t s = 0; s < rp.walk.steps.size() && s < before->steps.size(); ++s) {
      const Eigen::Vector2d delta = rp.walk.steps[s].position.head<2>() - before->steps[s].position.head<2>();
      if (delta.norm() > 0) d.moved.push_back({int(s), delta});
    }
    r.decisions.push_back(d);
    before = &rp.walk;
  }
  return r;
}

namespace {

const std::vector<const sim::LogColumn*>& timeline_columns() {
  static const std::vector<const sim::LogColumn*> cols = [] {
    std::vector<const sim::LogColumn*> c;
    for (const char* name :
         {"t_s", "phase", "step", "ideal_com_x_m", "ideal_com_y_m", "ideal_zmp_x_m", "ideal_zmp_y_m", "fext_raw_x_n",
          "fext_raw_y_n", "fext_raw_z_n", "fext_x_n", "fext_y_n", "fext_z_n", "pdis_x_m", "pdis_y_m", "xdis_x_m",
          "xdis_y_m", "xdotdis_x_mps", "xdotdis_y_mps", "selector_x_m", "selector_y_m", "alpha_x", "alpha_y",
          "zdis_x_m", "zdis_y_m", "zmp_cmd_x_m", "zmp_cmd_y_m", "target_step", "target_x_m", "target_y_m"})
      c.push_back(sim::log_column_named(name));
    return c;
  }();
  return cols;
}

io::Json deltas_json(const std::vector<sim::StepDelta>& v) {
  io::Json j = io::Json::array();
  for (const auto& m : v) j.push_back({{"index", m.index}, {"delta", {m.delta.x(), m.delta.y()}}});
  return j;
}

}  // namespace

const std::string& timeline_header() {
  static const std::string h = [] {
    std::string s;
    for (const auto* c : timeline_columns()) s += (s.empty() ? "" : ",") + c->name;
    return s;
  }();
  return h;
}

void write_timeline_row(io::CsvWriter& csv, const sim::Tick& t) {
  for (const auto* c : timeline_columns()) sim::write_log_cell(csv, *c, t);
  csv.end_row();
}

io::Json replay_summary_json(const Replay& r, const fit::Log& log, const ReplaySetup& setup) {
  const sim::SimConfig& c = setup.cfg;
  io::Json decisions = io::Json::array();
  std::optional<double> first_out;
  std::size_t out_ticks = 0;
  for (const sim::Tick& tk : r.ticks)
    if (tk.alpha[0] != 0 || tk.alpha[1] != 0) {
      if (!first_out) first_out = tk.t;
      ++out_ticks;
    }
  for (const ReplayDecision& d : r.decisions) {
    double largest = 0;
    for (const auto& m : d.moved) largest = std::max(largest, m.delta.norm());
    decisions.push_back({{"t_s", d.t},
                         {"selector_m", {d.selector[0], d.selector[1]}},
                         {"alpha", {d.alpha[0], d.alpha[1]}},
                         {"moved_steps", deltas_json(d.moved)},
                         {"largest_move_m", largest}});
  }
  // the replayed values against the logged ones (what changed with these parameters)
  io::Json against = io::Json::object();
  auto compare = [&](const char* key, std::initializer_list<std::pair<fit::Sig, int>> sigs, auto get) {
    double worst = 0;
    for (const auto& [sig, axis] : sigs) {
      if (!log.usable(sig)) {
        against[key] = nullptr;
        return;
      }
      for (std::size_t k = 0; k < r.ticks.size(); ++k) worst = std::max(worst, std::abs(get(r.ticks[k], axis) - log[sig][k]));
    }
    against[key] = worst;
  };
  using S = fit::Sig;
  compare("fext_max_abs_n", {{S::fext_x, 0}, {S::fext_y, 1}, {S::fext_z, 2}},
          [](const sim::Tick& t, int a) { return t.fext(a); });
  compare("pdis_max_abs_m", {{S::pdis_x, 0}, {S::pdis_y, 1}}, [](const sim::Tick& t, int a) { return t.p_dis[a]; });
  compare("xdis_max_abs_m", {{S::xdis_x, 0}, {S::xdis_y, 1}}, [](const sim::Tick& t, int a) { return t.x_dis[a]; });
  compare("zmp_cmd_max_abs_m", {{S::zmp_cmd_x, 0}, {S::zmp_cmd_y, 1}}, [](const sim::Tick& t, int a) { return t.p_cmd[a]; });
  io::Json parameters = sim::controller_json(c, r.result.poles);
  parameters["dt_s"] = c.dt;
  parameters["robot"] = log.robot_source;
  parameters["walk"] = log.walk_source;
  return {{"schema", "gaitkit.replay/1"},
          {"source", log.source},
          {"rows", r.rows},
          {"rows_replayed", r.rows_replayed},
          {"parameters", parameters},
          {"parameters_from", setup.from},
          {"out_of_bounds", {{"first_s", first_out ? io::Json(*first_out) : io::Json(nullptr)}, {"ticks", out_ticks}}},
          {"first_step_s", r.decisions.empty() ? io::Json(nullptr) : io::Json(r.decisions.front().t)},
          {"decisions", decisions},
          {"modified_steps", deltas_json(r.result.modified_steps)},
          {"against_log", against},
          {"note",
           "open loop over the recording: the controller sees the recorded sensors and COG state whatever it "
           "decides; after its first decision that differs from the recorded one, the recorded motion no longer "
           "follows from its decisions"}};
}

}  // namespace gaitkit::log
