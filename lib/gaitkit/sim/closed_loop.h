#pragma once
// The paper's controller (Sec. III and V, corrected) in closed loop on a simulated LIPM.
//
// Plant, per axis: M xdd = M w^2 (x - p) + F_ext, integrated exactly over each control
// period with p and F_ext held (the effective ZMP p - F_ext / (M w^2) is constant). The
// realised ZMP p is the commanded one saturated to the support polygon (one sole in SS,
// the convex hull of both in DS and rest).
// Sensors: ankle F/T wrenches (ground reaction split between the feet by the ZMP),
// IMU base acceleration; noise, bias and delay per channel (sensors.h).
// Controller, every tick:
//   ideal COG/ZMP from the current plan; x_dis = x - x_ideal, xdot_dis likewise;
//   F_ext by (24) and the exact discrete LPF (25) (ERRATA E10); its ZMP equivalent
//   p_F by (26)-(27) (ERRATA E11); the feedback state z = p_cmd - p_ideal + p_F (the
//   total ZMP disturbance of (4)) with u = k1 x_dis + k2 xdot_dis + k3 z (ERRATA E1),
//   p_cmd += u dt; selector e = (x_dis - p_F) + xdot_dis / w against the support bounds
//   about p_ideal, alpha (28) (ERRATA E12); when alpha != 0 (and stepping is allowed,
//   the swing foot not locked) the walk is re-planned by the reactive step from the ideal
//   state + alpha dis, after which the feedback keeps (1 - alpha) of the disturbance.
// Strategies: combined (the paper), feedback (no stepping), step (alpha = 1 whenever the
// selector is out of bounds: the whole disturbance goes to the step; the feedback still
// handles what stays within the bounds), none (open loop: p_cmd = p_ideal).
// Fall: the COG deviates from the current plan by more than fall_distance, or after
// the last landing the capture point x + xdot/w leaves the support polygon. Recovered:
// no fall, and at the end (plan + settle time) the COG is at rest (|v| < 0.05 m/s)
// over the final support polygon.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "gaitkit/control/feedback.h"
#include "gaitkit/io/csv.h"
#include "gaitkit/io/json.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/robot/robot.h"
#include "gaitkit/sim/push_profile.h"
#include "gaitkit/sim/sensors.h"

namespace gaitkit::sim {

enum class Strategy { Combined, Feedback, Step, None };
const char* to_string(Strategy s);
Strategy strategy_from_string(const std::string& s);  ///< InputError for an unknown name

struct SensorSetup {
  ChannelNoise force{0, 0, 0};   ///< N
  ChannelNoise torque{0, 0, 0};  ///< N m
  ChannelNoise imu{0, 0, 0};     ///< m/s^2
  std::uint64_t seed = 1;
};

struct SimConfig {
  double dt = 0.001;
  /// Feedback poles; empty: default {-0.5, -w, -20}.
  std::optional<control::Poles> poles;
  bool limit_poles = false;  ///< {0, -w, -inf} (10): the ZMP jumps to x0 + v0/w (ERRATA E2)
  double lpf_cutoff = 20.0;  ///< rad/s
  Strategy strategy = Strategy::Combined;
  double lock = 0.2;  ///< s before landing in which the swing foot cannot change
  /// Bound on each step modification per axis (kinematic reach), m; empty: unbounded.
  std::optional<double> max_deviation = 0.25;
  double fall_distance = 0.25;
  double settle = 1.0;
  int window = 3;
  double replan_period = 0.02;  ///< minimum time between two reactive re-plans, s
  /// What the reactive step is handed (ERRATA E12): false, the paper's x(T1) += alpha x_dis,
  /// xdot(T1) += alpha xdot_dis (a capture-point shift alpha (x_dis + xdot_dis/w), which
  /// leaves the selector alpha p_dis off the bound, closed by later re-plans); true, the
  /// shift alpha e (x(T1) += alpha (x_dis - p_dis)), which puts the selector exactly on it.
  bool shift_selector = false;
  SensorSetup sensors;
};

/// One control tick, as logged.
struct Tick {
  double t = 0;
  plan::Phase phase = plan::Phase::Rest;
  int step = -1;
  std::array<double, 2> ideal_x{}, ideal_v{}, ideal_p{};
  std::array<double, 2> x{}, v{}, a{}, p{}, p_cmd{}, p_meas{};
  Wrench right, left;
  Eigen::Vector3d imu = Eigen::Vector3d::Zero(), push = Eigen::Vector3d::Zero();
  Eigen::Vector3d fext_raw = Eigen::Vector3d::Zero(), fext = Eigen::Vector3d::Zero();
  std::array<double, 2> p_dis{}, x_dis{}, xdot_dis{}, z_dis{}, selector{}, alpha{};
  int target_step = -1;
  std::array<double, 2> target{};
};

struct StepDelta {
  int index = 0;
  Eigen::Vector2d delta = Eigen::Vector2d::Zero();
};

struct SimResult {
  bool recovered = false;
  std::optional<double> fall_time;
  std::string fall_reason;  ///< "" when none
  double peak_zmp_deviation = 0;  ///< max |p - p_ideal| (the current plan's ideal ZMP), m
  double peak_cog_deviation = 0;  ///< max |x - x_ideal|, m
  std::vector<StepDelta> modified_steps;
  int replans = 0;
  std::size_t ticks = 0;
  control::Poles poles;
  plan::Footsteps final_walk;
};

using TickSink = std::function<void(const Tick&)>;

/// Runs the closed loop over the walk (a rest plan) with an optional push.
SimResult simulate(const plan::Footsteps& walk, const robot::Robot& robot, const std::optional<SimPush>& push,
                   const SimConfig& cfg, const TickSink& sink = {});

/// Log CSV header (units in the names) and one row per tick.
extern const char* const kLogHeader;
void write_log_row(io::CsvWriter& w, const Tick& t);

io::Json summary_to_json(const SimResult& r, const SimConfig& cfg, const robot::Robot& robot,
                         const std::optional<SimPush>& push);
/// The sidecar log.csv.meta.json: what is needed to interpret the log (robot, walk,
/// sensor setup, dt, controller parameters).
io::Json log_meta_json(const plan::Footsteps& walk, const robot::Robot& robot, const std::optional<SimPush>& push,
                       const SimConfig& cfg, const SimResult& r);

}  // namespace gaitkit::sim
