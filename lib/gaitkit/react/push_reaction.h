#pragma once
// Sec. V in one call (gait-react --push): estimated external force -> ZMP disturbance
// (26)-(27) (ERRATA E11) -> selector and alpha (28) on all four bounds (ERRATA E12) ->
// reactive step: the QP (19)-(21) on a window cut from the walk at t, from the COG state
// x(T1) + alpha x_dis, xdot(T1) + alpha xdot_dis.
//
// The window (the stance foot fixed, `timing.first` = what remains of the current phase,
// the next `window` steps free) ends at rest over its last foot, which the walk itself
// does not: with no disturbance the window QP would already move the steps. The steps are
// therefore moved by the difference between the window solutions from the disturbed and
// from the ideal state (zero disturbance -> unchanged walk). Steps of the walk after the
// window move with the last window step. The trajectory is the walk re-planned from the
// disturbed state at t (replan.h), spliced onto the original before t.
#include <array>
#include <optional>

#include "gaitkit/control/disturbance.h"
#include "gaitkit/io/json.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/react/placement.h"
#include "gaitkit/react/step_timing.h"
#include "gaitkit/robot/robot.h"

namespace gaitkit::react {

/// The estimated form of gaitkit.push/1.
struct EstimatedPush {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< filtered F_ext at the base, N
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< base point x_B, m
  std::optional<double> mass;
  std::array<Eigen::Vector2d, 2> disturbance{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  std::optional<std::array<std::array<double, 2>, 2>> support;  ///< [lower, upper] per axis, rel. to the ZMP
};

/// Reads the estimated form; a "series" is interpolated at time t.
EstimatedPush estimated_push_from_document(const io::Document& doc, double t);

struct PushReactionOptions {
  int window = 3;
  PlacementOptions placement;
  double mass = 0;                                   ///< kg
  std::array<std::array<double, 2>, 2> support{};   ///< [lower, upper] per axis, rel. to the ZMP
  std::vector<int> locked;  ///< walk steps that must not move (e.g. the swing foot just before landing)
  /// With placement.max_deviation: the deviation is bounded about these positions (the walk
  /// before any reaction), so repeated reactions cannot add up beyond the reach; empty:
  /// about the walk being modified.
  std::vector<Eigen::Vector2d> reach_reference;
};

struct PushReaction {
  double t = 0;
  Eigen::Vector2d p_dis = Eigen::Vector2d::Zero();
  std::array<control::Selection, 2> selection;
  bool stepped = false;                 ///< false: everything went to feedback
  std::vector<int> window_steps;        ///< walk indices of the window (fixed then free)
  std::optional<Placement> placement;   ///< from the disturbed state
  plan::Footsteps window;               ///< window with its steps at the undisturbed solution
  std::vector<Eigen::Vector2d> deltas;  ///< per walk step (x, y)
  plan::Footsteps walk;                 ///< the modified walk
  plan::Plan trajectory;                ///< original before t, re-planned after
  std::optional<TimingChange> timing;   ///< the timing strategy's choice (sim/timed_step.h), when asked
  double share = 1.0;                   ///< the share of the shift the step took (sim/reach.h: < 1 when limited)
};

/// InputError unless a reactive step can start at t: inside the walk (check_inside_walk)
/// and not in a rest segment ("t = 7 s is in a rest segment; ...").
void check_walking_at(const plan::Plan& plan, double t);

/// The window document of a rest walk at time t (single start in SS, double in DS).
plan::Footsteps cut_window(const plan::Footsteps& walk, const plan::Plan& plan, double t, const plan::ComState& x_at,
                           int n_free, std::vector<int>* window_steps);

/// The reactive step alone: COG state at t = ideal + shift[a] per axis ([x, xdot]; the
/// paper: alpha x_dis, alpha xdot_dis); the window QP moves the free steps of the axes
/// with a non-zero shift (locked steps stay), the walk is re-planned from that state.
/// r.selection is left to the caller.
PushReaction reactive_step(const plan::Footsteps& walk, const plan::Plan& plan, double t,
                           const std::array<Eigen::Vector2d, 2>& shift, const PushReactionOptions& opt);

/// The footstep part of reactive_step only (r.trajectory left empty): cheap, for searches
/// over the shift; finish with replan_trajectory.
PushReaction reactive_walk(const plan::Footsteps& walk, const plan::Plan& plan, double t,
                           const std::array<Eigen::Vector2d, 2>& shift, const PushReactionOptions& opt);
/// Fills r.trajectory: the walk re-planned from the shifted state at r.t, spliced onto `plan`.
void replan_trajectory(PushReaction& r, const plan::Footsteps& walk, const plan::Plan& plan,
                       const std::array<Eigen::Vector2d, 2>& shift);

/// What (26)-(28) make of an estimated push at t: the ZMP disturbance, the selector per axis
/// and the shift the reactive step is handed (alpha times the disturbance, ERRATA E12).
struct PushSelection {
  Eigen::Vector2d p_dis = Eigen::Vector2d::Zero();
  std::array<control::Selection, 2> selection;
  std::array<Eigen::Vector2d, 2> shift;
};
PushSelection select_push(const plan::Plan& plan, double t, const EstimatedPush& push, const PushReactionOptions& opt);

/// select_push, then the reactive step for the whole shift (NumericalError when the QP has
/// no solution; sim::react_to_push_within_reach takes the largest share that has one).
PushReaction react_to_push(const plan::Footsteps& walk, const plan::Plan& plan, double t, const EstimatedPush& push,
                           const PushReactionOptions& opt);

/// The selector bounds (28) relative to the ideal ZMP at t from the robot's sole
/// rectangles: the stance sole in SS, the axis-aligned box of both soles in DS (each sole
/// rotated by its step's yaw), per axis [lower, upper]. InputError in a rest segment or when
/// the ideal ZMP at t is outside those soles.
std::array<std::array<double, 2>, 2> support_about_zmp(const robot::Robot& robot, const plan::Footsteps& walk,
                                                       const plan::Plan& plan, double t);

io::Json push_reaction_to_json(const PushReaction& r, const plan::Footsteps& reference);

}  // namespace gaitkit::react
