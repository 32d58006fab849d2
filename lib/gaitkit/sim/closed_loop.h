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
// handles what stays within the bounds), none (open loop: p_cmd = p_ideal), timing
// (combined, and each reactive step also chooses the remaining single-support time of the
// current step within SimConfig::timing, react/step_timing.h; with the bounds collapsed to
// the walk's durations it is combined).
// Fall: the COG deviates from the current plan by more than fall_distance, or after
// the last landing the capture point x + xdot/w leaves the support polygon. Recovered:
// no fall, and at the end (plan + settle time) the COG is at rest (|v| < 0.05 m/s)
// over the final support polygon.
// Early stop (RunOptions::early_stop, early_stop.h): the run ends as soon as its outcome
// is decided: at a fall, or once the rest of the run provably changes neither the outcome
// nor the peaks (SimResult::decided_at).
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gaitkit/control/estimator.h"
#include "gaitkit/control/feedback.h"
#include "gaitkit/io/time_grid.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/react/push_reaction.h"
#include "gaitkit/react/step_timing.h"
#include "gaitkit/sim/timed_step.h"
#include "gaitkit/robot/robot.h"
#include "gaitkit/sim/early_stop.h"
#include "gaitkit/sim/feasibility.h"
#include "gaitkit/sim/plant.h"
#include "gaitkit/sim/push_profile.h"
#include "gaitkit/sim/sensors.h"
#include "gaitkit/sim/support.h"
#include "gaitkit/sim/tick.h"

namespace gaitkit::sim {

enum class Strategy { Combined, Feedback, Step, None, Timing };
const char* to_string(Strategy s);
/// InputError for an unknown name ("unknown strategy 'x': expected ...").
Strategy strategy_from_string(const std::string& s);

inline constexpr double kRestSpeed = 0.05;          ///< m/s: "at rest" at the end of a run
inline constexpr double kCaptureTolerance = 1e-9;   ///< m: the capture point may touch the polygon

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
  /// The selector's bounds (28) lie this far inside the support polygon's extent on every
  /// side, m (a safety margin; negative widens them); 0: the polygon itself.
  double support_margin = 0;
  /// The reactive steps keep the robot's kinematic step limits (react/step_limits.h: no
  /// crossing, no overlapping soles, step length and width); false: the paper's QP.
  bool step_limits = true;
  /// The timing strategy's bounds on the current step's single support and the weight of a change.
  react::TimingLimits timing;
  SensorSetup sensors;
};

struct StepDelta {
  int index = 0;
  Eigen::Vector2d delta = Eigen::Vector2d::Zero();
};

/// What became of a run: recovered (at rest over the final support, no fall, every step of
/// the executed walk feasible), fell (a fall, or not at rest at the end), or infeasible (the
/// executed walk breaks a step check of feasibility.h: crossing, overlapping soles, reach or
/// the step limits; whatever the plant did with it, no robot takes that walk).
enum class Outcome { Recovered, Fell, Infeasible };
const char* to_string(Outcome o);  ///< "recovered", "fell", "infeasible"

struct SimResult {
  bool recovered = false;  ///< outcome == Recovered
  Outcome outcome = Outcome::Fell;
  /// The step checks of the executed walk (the final walk: the planned one with every
  /// reactive change; its ZMP is the plant's and is not checked here).
  std::vector<Violation> step_violations;
  std::optional<double> fall_time;
  std::string fall_reason;  ///< "" when none
  double peak_zmp_deviation = 0;  ///< max |p - p_ideal| (the current plan's ideal ZMP), m
  double peak_cog_deviation = 0;  ///< max |x - x_ideal|, m
  std::vector<StepDelta> modified_steps;
  int replans = 0;
  /// Re-plans whose reactive step could take only a share of the shift (the bounds or the
  /// step limits left no placement for all of it), and attempts that found none at all.
  int replans_limited = 0, replans_refused = 0;
  std::vector<double> replan_times;  ///< s, as logged (k dt): the ticks whose re-plan moved the walk
  std::size_t ticks = 0;  ///< ticks simulated
  /// Early stop: the time from which the outcome and the peaks were known (the run ended
  /// there, recovered); empty when the run went to its end or fall.
  std::optional<double> decided_at;
  control::Poles poles;
  plan::Footsteps final_walk;
  std::string plant;                  ///< Plant::name()
  /// The robot's COG estimate against the current plan over the run, m.
  double com_tracking_rms = 0, com_tracking_max = 0;
  /// Share of the ticks whose measured ZMP lies inside the support polygon of the feet in contact.
  double zmp_inside_support_fraction = 0;
};

using TickSink = std::function<void(const Tick&)>;

/// How a run is carried out (not what is simulated: the outcome is the same either way).
struct RunOptions {
  /// End the run once its outcome is decided (early_stop.h); off: to the end or the fall.
  bool early_stop = false;
  /// The decision margins of the walk as given (computed once and shared by a sweep's
  /// cells); computed on the first check when empty.
  std::shared_ptr<const DecisionMargins> margins;
  /// Run at most this many ticks (a replay over a recorded log ends with the log); 0: all.
  std::size_t tick_limit = 0;
  /// Declare falls (off: a replay over a recorded log, whose motion goes on whatever the
  /// replayed controller decides).
  bool judge = true;
};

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
  /// Runs the walk on the plant from its start with an optional push: start() + finish().
  SimResult run(Plant& plant, const std::optional<SimPush>& push, const TickSink& sink = {},
                const RunOptions& options = {});
  /// A run in steps. start(): back to t = 0 (the loop and the plant). run_undisturbed_to():
  /// the ticks before `tick` without a push, logging nothing (a sweep runs this common start
  /// of the runs whose pushes begin later once, copies the loop and the plant, and finishes
  /// each copy with its own push: the same bits as a whole run, since nothing depends on
  /// the push before it begins). finish(): the remaining ticks, with the push.
  void start(Plant& plant);
  void run_undisturbed_to(Plant& plant, std::size_t tick);
  SimResult finish(Plant& plant, const std::optional<SimPush>& push, const TickSink& sink = {},
                   const RunOptions& options = {});
  std::size_t next_tick() const { return next_tick_; }
  const control::Poles& poles() const { return poles_; }
  /// After copying a loop and its plant mid-run: the plant follows this loop's walk and plan
  /// (a plant may keep references to the walk it follows, Plant::follow).
  void rebind(Plant& plant) const { plant.follow(walk_, plan_); }
  /// The number of ticks of a full-length run.
  std::size_t n_ticks() const { return n_ticks_; }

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
  bool judge(const Plant& plant, double t, bool last_tick);
  bool tick(Plant& plant, std::size_t k, const std::optional<SimPush>& push, const TickSink& sink);
  bool decided(const Plant& plant, std::size_t next_tick, const RunOptions& options);

  // set-up
  plan::Footsteps walk0_;
  const robot::Robot& robot_;
  SimConfig cfg_;
  double mass_, gravity_;
  control::Poles poles_;
  control::FeedbackGains gains_;
  bool use_feedback_, use_stepping_;
  react::PushReactionOptions reaction_;
  std::size_t n_ticks_ = 0;
  StepTimingContext timing_;  ///< the timing strategy's (sim/timed_step.h)
  bool early_stop_applies_ = false;
  FeasibilityOptions feasibility_;         ///< the step checks of the executed walk
  std::vector<Violation> walk0_violations_;  ///< those of the walk as given
  DeviationModel deviation_;

  // state of the run
  std::size_t next_tick_ = 0;
  bool judge_ = true;  ///< RunOptions::judge of the run
  std::optional<io::TimeGrid> grid_;  ///< reported times (k dt at dt's precision)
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
  std::array<bool, 2> contact_{};              ///< right, left on the ground
  std::array<Eigen::Vector3d, 2> sensor_{};    ///< F/T sensor positions of the feet on the ground
  SimResult res_;
  double peak_zmp_dev2_ = 0;
  double tracking_sum2_ = 0;
  std::size_t zmp_inside_ = 0;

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
                   const SimConfig& cfg, const TickSink& sink = {}, const RunOptions& options = {});

}  // namespace gaitkit::sim

// The log and summary documents of a run (kept here for the tools that include this).
#include "gaitkit/sim/log_format.h"
#include "gaitkit/sim/summary.h"
