#include "gaitkit/sim/sensors.h"

#include <Eigen/Geometry>

#include "gaitkit/io/error.h"

namespace gaitkit::sim {

const char* to_string(ComAcceleration a) { return a == ComAcceleration::Imu ? "imu" : "kinematic"; }

ComAcceleration com_acceleration_from_string(const std::string& s) {
  for (ComAcceleration a : {ComAcceleration::Imu, ComAcceleration::Kinematic})
    if (s == to_string(a)) return a;
  throw InputError("unknown COG acceleration '" + s + "': expected imu or kinematic");
}

Wrench wrench_at_sensor(const Eigen::Vector3d& f, const Eigen::Vector3d& cop, const Eigen::Vector3d& sensor) {
  Wrench w;
  w.force = f;
  w.torque = (cop - sensor).cross(f);
  return w;
}

bool foot_zmp(const Wrench& w, const Eigen::Vector3d& sensor, double sole_z, Eigen::Vector2d& zmp) {
  if (w.force.z() < 1e-6) return false;
  const double d = sensor.z() - sole_z;
  zmp.x() = (-w.torque.y() - w.force.x() * d) / w.force.z() + sensor.x();
  zmp.y() = (w.torque.x() - w.force.y() * d) / w.force.z() + sensor.y();
  return true;
}

bool measured_zmp(const Wrench& right, const Eigen::Vector3d& sensor_r, const Wrench& left,
                  const Eigen::Vector3d& sensor_l, double sole_z, Eigen::Vector2d& zmp, std::array<bool, 2> contact) {
  Eigen::Vector2d pr, pl;
  const bool hr = contact[0] && foot_zmp(right, sensor_r, sole_z, pr);
  const bool hl = contact[1] && foot_zmp(left, sensor_l, sole_z, pl);
  if (!hr && !hl) return false;
  const double fr = hr ? right.force.z() : 0, fl = hl ? left.force.z() : 0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  if (hr) sum += pr * fr;
  if (hl) sum += pl * fl;
  zmp = sum / (fr + fl);
  return true;
}

}  // namespace gaitkit::sim
