#include "gaitkit/sim/summary.h"

#include <cmath>

#include "gaitkit/sim/closed_loop.h"

namespace gaitkit::sim {

io::Json poles_json(const control::Poles& p) {
  io::Json j = io::Json::array();
  for (const auto& z : p)
    j.push_back(!std::isfinite(z.real()) ? io::Json("-inf")
                : z.imag() == 0           ? io::Json(z.real())
                                          : io::Json{{"re", z.real()}, {"im", z.imag()}});
  return j;
}

io::Json noise_json(const ChannelNoise& n, const std::string& unit) {
  return {{"std_" + unit, n.std}, {"bias_" + unit, n.bias}, {"delay_s", n.delay}};
}

io::Json sensors_json(const SensorSetup& s) {
  return {{"force", noise_json(s.force, "n")},
          {"torque", noise_json(s.torque, "nm")},
          {"imu", noise_json(s.imu, "mps2")},
          {"com_acceleration", to_string(s.com_acceleration)},
          {"seed", s.seed}};
}

io::Json controller_json(const SimConfig& cfg, const control::Poles& poles) {
  return {{"poles", poles_json(poles)},
          {"lpf_cutoff_radps", cfg.lpf_cutoff},
          {"strategy", to_string(cfg.strategy)},
          {"lock_s", cfg.lock},
          {"window", cfg.window},
          {"max_deviation_m", cfg.max_deviation ? io::Json(*cfg.max_deviation) : io::Json(nullptr)},
          {"replan_period_s", cfg.replan_period},
          {"shift_selector", cfg.shift_selector},
          {"support_margin_m", cfg.support_margin},
          {"step_limits", cfg.step_limits}};
}

io::Json summary_to_json(const SimResult& r, const SimConfig& cfg, const robot::Robot& robot,
                         const std::optional<SimPush>& push) {
  io::Json mods = io::Json::array();
  for (const auto& m : r.modified_steps) mods.push_back({{"index", m.index}, {"delta", {m.delta.x(), m.delta.y()}}});
  return {{"schema", "gaitkit.simsummary/1"},
          {"recovered", r.recovered},
          {"outcome", to_string(r.outcome)},
          {"fall_time_s", r.fall_time ? io::Json(*r.fall_time) : io::Json(nullptr)},
          {"fall_reason", r.fall_reason.empty() ? io::Json(nullptr) : io::Json(r.fall_reason)},
          {"peak_zmp_deviation_m", r.peak_zmp_deviation},
          {"peak_cog_deviation_m", r.peak_cog_deviation},
          {"modified_steps", mods},
          {"replans", r.replans},
          {"replans_limited", r.replans_limited},
          {"replans_refused", r.replans_refused},
          {"plant", r.plant},
          {"com_tracking_rms_m", r.com_tracking_rms},
          {"com_tracking_max_m", r.com_tracking_max},
          {"zmp_inside_support_fraction", r.zmp_inside_support_fraction},
          {"ticks", r.ticks},
          {"parameters",
           {{"poles", poles_json(r.poles)},
            {"limit_poles", cfg.limit_poles},
            {"lpf_cutoff_radps", cfg.lpf_cutoff},
            {"strategy", to_string(cfg.strategy)},
            {"seed", cfg.sensors.seed},
            {"dt_s", cfg.dt},
            {"lock_s", cfg.lock},
            {"window", cfg.window},
            {"max_deviation_m", cfg.max_deviation ? io::Json(*cfg.max_deviation) : io::Json(nullptr)},
            {"step_limits", cfg.step_limits},
            {"fall_distance_m", cfg.fall_distance},
            {"settle_s", cfg.settle},
            {"robot", robot.name},
            {"push", push ? sim_push_to_json(*push) : io::Json(nullptr)}}}};
}

}  // namespace gaitkit::sim
