#pragma once
// Kinematic step limits: where a foot may land relative to the foot it steps from (the
// step before it in the walk), as linear inequalities on the two footstep positions, so
// that the foot-placement QP (19)-(21) keeps them as constraints and a reactive step
// never crosses or overlaps the stance foot.
//
// For steps k-1 (the foot stepped from, yaw theta) and k (the landing foot, side s = +1
// left, -1 right), d = p_k - p_{k-1}, e_x = (cos theta, sin theta), e_y = (-sin theta,
// cos theta) (that foot's frame):
//   width    s e_y.d >= max(min_step_width, h_{k-1}(s e_y) + h_k(-s e_y))  and, with
//            max_step_width, s e_y.d <= max_step_width. The landing foot stays on its own
//            side (no crossing) at least min_step_width from the stance foot, and its sole
//            on the far side of the line parallel to the stance foot's x axis that
//            touches the stance sole (h_j the support function of sole j, yawed with
//            its step, about the step position): the soles cannot overlap, whatever the
//            relative yaw (a sufficient, separating-axis condition);
//   length   |e_x.d| <= max_step_length;
//   reach    |d| <= max_step, kept as the 16-gon inscribed in that circle
//            (n_j.d <= max_step cos(pi/16), n_j at angles j pi/8): every point it allows
//            is within the reach.
// The width rows apply to consecutive steps of opposite sides (both sides given); length
// and reach to every consecutive pair. The bounds of the placement about the planned
// steps (--max-deviation) stay box bounds of the QP.
//
// Default min_step_width: the lateral distance of the two foot origins at which the soles,
// side by side and parallel, are kDefaultSoleGap apart (for the HRP-2 class soles of
// data/robots/robot.json, 0.13 + 0.02 = 0.15 m; its walks step 0.19 m wide).
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "gaitkit/plan/footsteps.h"
#include "gaitkit/robot/robot.h"

namespace gaitkit::react {

inline constexpr double kDefaultSoleGap = 0.02;  ///< m, between the soles at the default min_step_width
inline constexpr int kReachPolygonSides = 16;

enum class StepRowKind { Width, Length, Reach };
const char* to_string(StepRowKind k);  ///< "width", "length", "reach"

/// lo <= n . (p_k - p_{k-1}) <= hi (either may be infinite).
struct StepRow {
  int step = 0;  ///< k: the landing step (k - 1 is the one it steps from)
  StepRowKind kind = StepRowKind::Width;
  Eigen::Vector2d n = Eigen::Vector2d::Zero();
  double lo = 0, hi = 0;
};

/// The robot's step limits and soles (plain values; copied from the robot).
struct StepLimits {
  double min_width = 0;               ///< m
  std::optional<double> max_length;   ///< m
  std::optional<double> max_width;    ///< m
  std::optional<double> max_step;     ///< m (reach)
  /// Sole rectangles relative to the foot origin, sole axes: bounds x, y per side (right, left).
  std::array<std::array<robot::Interval, 2>, 2> soles{};
};

/// The robot's limits, min_step_width defaulting as above.
StepLimits step_limits(const robot::Robot& robot);
/// The default min_step_width of a robot's soles.
double default_min_step_width(const robot::Robot& robot);

/// The rows of the pair (k-1, k) of `walk` appended to `out` (none for k = 0).
void append_step_rows(const StepLimits& limits, const plan::Footsteps& walk, int k, std::vector<StepRow>& out);

/// How far the pair (k-1, k) at positions a, b violates row r (<= 0: satisfied), m.
double row_violation(const StepRow& r, const Eigen::Vector2d& a, const Eigen::Vector2d& b);

}  // namespace gaitkit::react
