#pragma once
// The summary document of one closed-loop run (gaitkit.simsummary/1) and the JSON forms
// of its parts that the log's sidecar shares.
#include <optional>

#include "gaitkit/control/feedback.h"
#include "gaitkit/io/json.h"
#include "gaitkit/robot/robot.h"
#include "gaitkit/sim/push_profile.h"
#include "gaitkit/sim/sensors.h"

namespace gaitkit::sim {

struct SimConfig;
struct SimResult;

/// Poles as numbers, {"re", "im"} objects for complex ones, "-inf" for the limit pole.
io::Json poles_json(const control::Poles& p);
/// {"std_<unit>", "bias_<unit>", "delay_s"}: `unit` is the channel's ("n", "nm", "mps2").
io::Json noise_json(const ChannelNoise& n, const std::string& unit);
/// {"force", "torque", "imu", "seed"}: the sensor noise of a run (sidecar, sweep fingerprint).
io::Json sensors_json(const SensorSetup& s);

/// The controller parameters of a run (the sidecar's "controller" block, which gait-log
/// replay reads back): poles, lpf_cutoff_radps, strategy, lock_s, window, max_deviation_m,
/// replan_period_s, shift_selector, support_margin_m.
io::Json controller_json(const SimConfig& cfg, const control::Poles& poles);

io::Json summary_to_json(const SimResult& r, const SimConfig& cfg, const robot::Robot& robot,
                         const std::optional<SimPush>& push);

}  // namespace gaitkit::sim
