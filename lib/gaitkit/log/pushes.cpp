#include "gaitkit/log/pushes.h"

#include <cmath>
#include <numbers>

#include "gaitkit/fit/signals.h"
#include "gaitkit/sim/push_profile.h"

namespace gaitkit::log {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
const char* const kWho = "gait-log pushes";

io::Json cycle_json(const std::optional<StepCycle>& c) {
  if (!c) return nullptr;
  return {{"phase", plan::to_string(c->phase)},
          {"phase_fraction", c->phase_fraction},
          {"step", c->step ? io::Json(*c->step) : io::Json(nullptr)},
          {"cycle_time_s", c->step ? io::Json(c->cycle_time) : io::Json(nullptr)},
          {"cycle_fraction", c->step ? io::Json(c->cycle_fraction) : io::Json(nullptr)}};
}

io::Json push_json(const LogPush& lp, std::size_t index) {
  const DetectedPush& p = lp.force;
  return {{"index", index},
          {"onset_s", p.onset},
          {"end_s", p.end},
          {"duration_s", p.end - p.onset},
          {"impulse_ns", p.impulse_norm},
          {"impulse_vector_ns", {p.impulse[0], p.impulse[1]}},
          {"peak_n", p.peak},
          {"direction_deg", p.direction * kDeg},
          {"height_m", lp.height},
          {"height_source", lp.height_source},
          {"step_cycle", cycle_json(lp.cycle)},
          {"uncertainty",
           {{"onset_s", p.onset_std},
            {"impulse_ns", p.impulse_std},
            {"impulse_vector_ns", {p.impulse_axis_std[0], p.impulse_axis_std[1]}},
            {"peak_n", p.peak_std},
            {"direction_deg", p.direction_std * kDeg},
            {"impulse_from", p.white_noise_std ? "white-noise formula" : "quiet windows of the log"}}}};
}

// A CSV field: quoted (RFC 4180) when it holds a delimiter, a quote or a line break.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

LogPushes analyse_pushes(const fit::Log& log, const DetectorOptions& opt) {
  const fit::LogContext ctx = fit::log_context(log, kWho);
  const std::vector<double> raw = fit::raw_external_force(log, ctx, kWho);  // (24), ERRATA E10
  const std::vector<double>& t = log[fit::Sig::time];
  const Detection det = detect_pushes(t, raw, 3, opt);
  LogPushes r;
  r.source = log.source;
  r.samples = log.rows;
  r.duration = t.back() - t.front();
  r.dt = r.duration / double(log.rows - 1);
  r.mass = ctx.mass;
  r.model_source = ctx.source;
  r.noise = det.noise;
  r.rejected = det.rejected;
  std::optional<plan::Plan> plan;
  if (log.walk) plan = plan::plan_analytic(*log.walk);
  for (const DetectedPush& p : det.pushes) {
    LogPush lp;
    lp.force = p;
    if (plan) {
      lp.cycle = step_cycle_at(*plan, p.onset);
      lp.height = plan->segments()[plan->segment_at(std::clamp(p.onset, plan->t_begin(), plan->t_end()))].spec.height;
      lp.height_source = "assumed: COG height of the walk at the onset";
    } else {
      lp.height = log.robot->com_height;
      lp.height_source = "assumed: COG height of the robot";
    }
    r.pushes.push_back(lp);
  }
  return r;
}

io::Json pushes_to_json(const std::vector<LogPushes>& logs, const DetectorOptions& opt) {
  io::Json list = io::Json::array();
  std::size_t total = 0;
  for (const LogPushes& l : logs) {
    io::Json pushes = io::Json::array();
    for (std::size_t i = 0; i < l.pushes.size(); ++i) pushes.push_back(push_json(l.pushes[i], i));
    total += l.pushes.size();
    list.push_back({{"source", l.source},
                    {"samples", l.samples},
                    {"duration_s", l.duration},
                    {"dt_s", l.dt},
                    {"mass_kg", l.mass},
                    {"model", l.model_source},
                    {"noise",
                     {{"baseline_n", {l.noise.baseline[0], l.noise.baseline[1]}},
                      {"sample_std_n", {l.noise.sample_std[0], l.noise.sample_std[1]}},
                      {"smoothed_std_n", l.noise.smoothed_std},
                      {"quiet_fraction", l.noise.quiet_fraction}}},
                    {"threshold_n", {{"high", l.noise.threshold_high}, {"low", l.noise.threshold_low}}},
                    {"rejected_events", l.rejected},
                    {"pushes", pushes}});
  }
  return {{"schema", "gaitkit.pushes/1"},
          {"signal", "raw F_ext (24) from the ankle wrenches and the IMU (ERRATA E10)"},
          {"detector",
           {{"smooth_s", opt.smooth},
            {"k_sigma", opt.k_sigma},
            {"k_low", opt.k_low},
            {"min_force_n", opt.min_force},
            {"min_duration_s", opt.min_duration},
            {"guard_s", opt.guard}}},
          {"logs", list},
          {"total_pushes", total}};
}

const std::string& pushes_csv_header() {
  static const std::string h =
      "log,push,onset_s,end_s,duration_s,impulse_ns,impulse_x_ns,impulse_y_ns,peak_n,direction_deg,height_m,phase,"
      "phase_fraction,step,cycle_time_s,cycle_fraction,onset_std_s,impulse_std_ns,peak_std_n,direction_std_deg,noise_std_n,"
      "threshold_n";
  return h;
}

void write_pushes_csv(io::CsvWriter& csv, const LogPushes& log) {
  for (std::size_t i = 0; i < log.pushes.size(); ++i) {
    const LogPush& lp = log.pushes[i];
    const DetectedPush& p = lp.force;
    csv.text(csv_field(log.source)).integer((long long)i).num(p.onset).num(p.end).num(p.end - p.onset).num(p.impulse_norm);
    csv.num(p.impulse[0]).num(p.impulse[1]).num(p.peak).num(p.direction * kDeg).num(lp.height);
    if (lp.cycle) {
      csv.text(plan::to_string(lp.cycle->phase)).num(lp.cycle->phase_fraction);
      if (lp.cycle->step)
        csv.integer(*lp.cycle->step).num(lp.cycle->cycle_time).num(lp.cycle->cycle_fraction);
      else
        csv.text("").text("").text("");
    } else {
      csv.text("").text("").text("").text("").text("");
    }
    csv.num(p.onset_std).num(p.impulse_std).num(p.peak_std).num(p.direction_std * kDeg);
    csv.num(log.noise.smoothed_std).num(log.noise.threshold_high);
    csv.end_row();
  }
}

io::Json push_document(const LogPush& lp) {
  const DetectedPush& p = lp.force;
  sim::SimPush s;
  s.onset = std::max(0.0, p.onset);
  s.duration = p.end - p.onset;
  s.profile = sim::Profile::Rectangle;
  s.magnitude = p.impulse_norm / s.duration;
  s.direction = p.direction;
  s.height = lp.height;
  io::Json j = sim::sim_push_to_json(s);
  return j;
}

}  // namespace gaitkit::log
