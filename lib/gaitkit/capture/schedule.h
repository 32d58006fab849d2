#pragma once
// The walk ahead of a push as capturability sees it: from the push's first tick t0 on,
// the contact phases of the walk's fixed schedule (which feet are on the ground when),
// the steps that land after t0 and where each foot can be.
//
// What can move is what the closed loop may move (sim/closed_loop.h, sim/reach.h):
//   - a foot on the ground at t0 stays where the walk has it;
//   - a step landing after t0 moves within `max_deviation` per axis about its place in the
//     walk (the reactive step's reach, --max-deviation), unless it lands within `lock` of t0
//     (the swing foot lock: it lands where the walk has it); optionally also within
//     `max_step` per axis of the step before it (a box about the stance foot over the
//     robot's reach disc, which contains the closed loop's reach polygon);
//   - with `step_limits` (the closed loop's, react/step_limits.h), a landing step k also
//     keeps the rows of the pair (k-1, k) whose normal is an axis (an unyawed stance foot:
//     the width rows on y, the length rows on x) as intervals of c_k - c_{k-1} on that axis;
//     rows along other directions (yawed feet) are left out: a relaxation, so the envelope
//     stays an upper bound for every controller under the same limits;
//   - the timing is the walk's, or, with `single_support` (the timing strategy's bounds), the
//     single support of every step (the current one included) lasts anywhere in [lo, hi]
//     (and ends after t0); a step then counts as moving when it could land `lock` after t0
//     with every single support before it at its longest.
// Soles: the sole rectangle of each foot (yawed with its step) is replaced by its
// axis-aligned bounding box, and a double support by the bounding box of its two soles:
// supersets of the true polygons, so the envelope stays an upper bound, and the axes
// decouple (exact for single supports of unyawed feet).
#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/react/step_limits.h"
#include "gaitkit/robot/robot.h"

namespace gaitkit::capture {

using Interval = std::array<double, 2>;  ///< [lo, hi]

struct CaptureLimits {
  /// Reach about the walk's step per axis, m (the closed loop's --max-deviation); empty: unbounded.
  std::optional<double> max_deviation = 0.25;
  /// Reach about the stance foot per axis, m (e.g. the robot's max_step); empty: none.
  std::optional<double> max_step;
  double lock = 0.2;  ///< s: a step landing sooner than this after t0 cannot move
  int max_steps = 3;  ///< N_max: the largest number of steps the envelope considers
  /// The closed loop's kinematic step limits (its SimConfig::step_limits); empty: none.
  std::optional<react::StepLimits> step_limits;
  /// Step timing: each single support lasts anywhere in [lo, hi] s; empty: the walk's durations.
  std::optional<Interval> single_support;
};

struct ScheduleFoot {
  Eigen::Vector2d nominal = Eigen::Vector2d::Zero();  ///< where the walk has the step
  std::array<Interval, 2> sole{};   ///< per axis: the sole's bounding box about the foot position
  std::array<Interval, 2> range{};  ///< per axis: where the foot can be (the nominal when it cannot move)
  double landing = 0;               ///< s; -inf when on the ground from the start
  bool moves = false;               ///< lands after t0, not locked, and may move
  /// Per axis: the interval of (this foot - the foot before it) that max_step and the step
  /// limits allow (+-inf where none).
  std::array<Interval, 2> step{Interval{-INFINITY, INFINITY}, Interval{-INFINITY, INFINITY}};
};

/// A contact phase of the walk (a segment of its plan, not clipped to t0): the feet (walk
/// step indices) on the ground; a single support's duration may vary (CaptureLimits::single_support).
struct SchedulePhase {
  double t_begin = 0, t_end = 0;  ///< the walk's
  std::vector<int> feet;
  bool single = false;
  int landing = -1;  ///< a double support onto a step landing after t0: that step
};

struct CaptureSchedule {
  double t0 = 0;
  double omega = 0;
  Eigen::Vector2d xi0 = Eigen::Vector2d::Zero();  ///< the walk's (undisturbed) capture point at t0
  std::vector<int> stance;                        ///< the feet on the ground at t0
  std::vector<SchedulePhase> phases;              ///< from the one holding t0 to the end of the walk
  std::vector<int> landings;                      ///< steps landing after t0, in order
  std::optional<Interval> single_support;         ///< CaptureLimits::single_support
  std::vector<ScheduleFoot> feet;                 ///< by walk step
};

/// The schedule of a rest walk (its analytic plan `plan`) on `robot` from t0 (inside the
/// walk). InputError when the COG height (omega) changes over the walk: the capture
/// point's closed form needs one omega.
CaptureSchedule capture_schedule(const plan::Footsteps& walk, const plan::Plan& plan, const robot::Robot& robot,
                                 double t0, const CaptureLimits& limits);

}  // namespace gaitkit::capture
