#pragma once
// The paper's controller (Sec. III and V, corrected) in closed loop on a plant (plant.h;
// the LIPM plant, lipm_plant.h, by default).
//
// Every control tick (ClosedLoop, one method per phase):
//   measure   the plant's sensors: ankle wrenches, IMU, the robot's COG estimate; the
//             measured ZMP from the wrenches over the feet the walk has on the ground;
//   estimate  F_ext by (24) and the exact discrete LPF (25) (ERRATA E10); its ZMP
//             equivalent p_F by (26)-(27) (ERRATA E11);
//   select    x_dis = x - x_ideal, xdot_dis likewise; selector e = (x_dis - p_F) +
//             xdot_dis / w against the support bounds about p_ideal, alpha (28) (ERRATA E12);
//   react     when alpha != 0 (and stepping is allowed, the swing foot not locked) the walk
//             is re-planned by the reactive step from the ideal state + alpha dis (within the
//             reach, reach.h), after which the feedback keeps (1 - alpha) of the disturbance;
//   feedback  z = p_cmd - p_ideal + p_F (the total ZMP disturbance of (4)),
//             u = k1 x_dis + k2 xdot_dis + k3 z (ERRATA E1), p_cmd += u dt;
//   actuate   the plant advances one period under the ZMP command;
//   log       the tick (tick.h), peaks;
//   judge     fall or not, from the ground truth.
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

#include "gaitkit/control/estimator.h"
#include "gaitkit/control/feedback.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/react/push_reaction.h"
#include "gaitkit/robot/robot.h"
#include "gaitkit/sim/plant.h"
#include "gaitkit/sim/push_profile.h"
#include "gaitkit/sim/sensors.h"
#include "gaitkit/sim/support.h"
#include "gaitkit/sim/tick.h"

namespace gaitkit::sim {

enum class Strategy { Combined, Feedback, Step, None };
const char* to_string(Strategy s);
/// InputError for an unknown name ("unknown strategy 'x': expected ...").
Strategy strategy_from_string(const std::string& s);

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

/// InputError unless the control period dt divides every phase of the plan (the
/// controller switches contacts on ticks).
void check_control_period(const plan::Plan& plan, double dt);

/// The controller of one walk on one robot: immutable set-up (gains, reach, options) and
/// the state of a run, reset by every run().
class ClosedLoop {
 public:
  /// InputError when the walk is not a rest walk, the control period is not positive or
  /// does not divide the phases, or the robot has no mass.
  ClosedLoop(const plan::Footsteps& walk, const robot::Robot& robot, const SimConfig& cfg);
  /// Runs the walk on the plant from its start with an optional push.
  SimResult run(Plant& plant, const std::optional<SimPush>& push, const TickSink& sink = {});
  const control::Poles& poles() const { return poles_; }

 private:
  void reset(Plant& plant);
  void measure(Plant& plant, double t, const Eigen::Vector3d& push);
  void estimate();
  void select();
  void react(Plant& plant, double t);
  void feedback();
  void actuate(Plant& plant, double t, const Eigen::Vector3d& push);
  /// t_reported: t as the log shows it (k dt at dt's precision, io::TimeGrid)
  void log(const Plant& plant, double t, double t_reported, const Eigen::Vector3d& push, const TickSink& sink);
  bool judge(double t, bool last_tick);

  // set-up
  plan::Footsteps walk0_;
  const robot::Robot& robot_;
  SimConfig cfg_;
  double mass_, gravity_;
  control::Poles poles_;
  control::FeedbackGains gains_;
  bool use_feedback_, use_stepping_;
  react::PushReactionOptions reaction_;

  // state of the run
  plan::Footsteps walk_;
  plan::Plan plan_;
  std::vector<double> land_;
  std::size_t plan_version_ = 0;
  double last_replan_ = 0;
  control::LowPass lpf_;
  std::array<double, 2> pd_{};  ///< feedback ZMP offset p_cmd - p_ideal
  // the controller's view of the support (changes with the segment or a re-plan)
  std::size_t support_segment_ = 0, support_version_ = 0;
  std::vector<int> feet_;
  Polygon polygon_;
  SimResult res_;
  double peak_zmp_dev2_ = 0;

  // the tick's working values, phase to phase
  struct Now {
    double tq = 0, omega = 0;
    plan::PlanState ideal;        ///< of the plan at the start of the tick
    std::size_t version = 0;      ///< plan version at the start of the tick
    std::array<double, 2> x{}, v{};  ///< the robot's COG estimate
    Eigen::Vector2d p_meas = Eigen::Vector2d::Zero(), p_F = Eigen::Vector2d::Zero();
    std::array<control::Selection, 2> sel;
    std::array<Eigen::Vector2d, 2> dis;
    std::array<double, 2> p_cmd{}, u{};
    Eigen::Vector2d p_real = Eigen::Vector2d::Zero();
  } now_;
  Tick tk_;
};

/// Runs the closed loop over the walk (a rest walk) on the LIPM plant with an optional push.
SimResult simulate(const plan::Footsteps& walk, const robot::Robot& robot, const std::optional<SimPush>& push,
                   const SimConfig& cfg, const TickSink& sink = {});

}  // namespace gaitkit::sim

// The log and summary documents of a run (kept here for the tools that include this).
#include "gaitkit/sim/log_format.h"
#include "gaitkit/sim/summary.h"
