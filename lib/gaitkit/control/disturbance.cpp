#include "gaitkit/control/disturbance.h"

#include <Eigen/Geometry>

namespace gaitkit::control {

// (26)-(27), ERRATA E11.
Eigen::Vector2d zmp_disturbance(const Eigen::Vector3d& base, const Eigen::Vector3d& zmp, const Eigen::Vector3d& force,
                                double mass, double gravity, double base_zdd) {
  const Eigen::Vector3d moment = (base - zmp).cross(force);
  const double fz = mass * (gravity + base_zdd);
  return {-moment.y() / fz, moment.x() / fz};
}

Eigen::Vector2d zmp_disturbance_as_printed(const Eigen::Vector3d& base, const Eigen::Vector3d& zmp,
                                           const Eigen::Vector3d& force) {
  const Eigen::Vector3d moment = (base - zmp).cross(force);
  return {-moment.y() / force.z(), moment.x() / force.z()};
}

// (28), ERRATA E12.
Selection select(double x_dis, double xdot_dis, double p_dis, double omega, double lower, double upper) {
  Selection s;
  s.e = (x_dis - p_dis) + xdot_dis / omega;
  if (s.e > upper) {
    s.alpha = (s.e - upper) / s.e;
    s.side = 1;
  } else if (s.e < lower) {
    s.alpha = (s.e - lower) / s.e;  // not (e + X_lower)/e
    s.side = -1;
  }
  return s;
}

}  // namespace gaitkit::control
