#pragma once
// Which feet are on the ground, and where their soles and sensors are: the one home of
// these facts for the closed loop (sim), the identification (fit) and the analyses of
// recorded logs. A rest walk (plan::Footsteps with start phase "rest") has the
// segments rest_start, (SS, DS)*, SS, rest_end; the feet in contact are
//   SS on step i          step i (the stance foot);
//   DS onto step i        steps i-1 (leaving) and i (landing);
//   the initial rest      steps 0 and 1;  the final rest  the last two steps.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/robot/robot.h"
#include "gaitkit/sim/support.h"

namespace gaitkit::sim {

/// 0 for the right foot, 1 for the left (robot::index of robot::side_of).
inline std::size_t side_index(plan::Side s) { return robot::index(robot::side_of(s)); }

/// The step indices on the ground during segment `index` (of `n_segments`) of a rest
/// walk with `n_steps` steps, in the walk's order (see the table above).
std::vector<int> feet_in_contact(const plan::Segment& seg, std::size_t index, std::size_t n_steps);

/// The feet of `feet` by robot side (right, left): nullptr for a foot in the air.
std::array<const plan::Step*, 2> feet_by_side(const plan::Footsteps& walk, const std::vector<int>& feet);

/// Landing time of each step: the start of the DS onto it (-inf for the two initial feet,
/// which are on the ground from the start).
std::vector<double> landing_times(const plan::Plan& p, std::size_t n_steps);

/// Height of the ankle F/T sensor origin above the sole of foot `s`: the sensor's when the
/// robot has one in that foot, else the ankle's.
double sensor_height(const robot::Robot& r, robot::Side s);
/// World position of the ankle F/T sensor of a foot standing on `step`: above the sole
/// origin at sensor_height.
Eigen::Vector3d sensor_position(const robot::Robot& r, const plan::Step& step);

/// The sole rectangle of the robot's foot standing on `step`, yawed with it.
Polygon sole_polygon(const robot::Robot& r, const plan::Step& step);
/// The convex hull of the soles of the feet `feet` of the walk.
Polygon support_polygon(const robot::Robot& r, const plan::Footsteps& walk, const std::vector<int>& feet);

}  // namespace gaitkit::sim
