#include "gaitkit/robot/robot.h"

#include <cmath>
#include <tuple>

#include "gaitkit/robot/model.h"

namespace gaitkit::robot {

const char* to_string(Side s) { return s == Side::Left ? "left" : "right"; }

Eigen::Isometry3d Foot::sole_in_link() const { return pose_from_xyz_rpy(sole_xyz, sole_rpy); }

const FtSensor* Robot::ft_sensor(Side s) const {
  for (const FtSensor& f : ft_sensors)
    if (f.foot == s) return &f;
  return nullptr;
}

double lipm_omega(double gravity, double com_height) { return std::sqrt(gravity / com_height); }

std::pair<Interval, Interval> rectangle_bounds(const Foot& f) {
  const Eigen::Vector2d off = f.center - f.ankle.head<2>();
  return {Interval{off.x() - f.length / 2, off.x() + f.length / 2},
          Interval{off.y() - f.width / 2, off.y() + f.width / 2}};
}

void complete_foot(Foot& f, bool bounds_known) {
  f.offset = f.center - f.ankle.head<2>();
  if (!bounds_known) std::tie(f.bounds_x, f.bounds_y) = rectangle_bounds(f);
}

}  // namespace gaitkit::robot
