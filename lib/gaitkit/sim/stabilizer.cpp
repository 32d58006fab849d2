#include "gaitkit/sim/stabilizer.h"

#include <algorithm>

namespace gaitkit::sim {

ZmpDistribution distribute_zmp(const Eigen::Vector2d& p_d, const std::array<const Polygon*, 2>& soles) {
  ZmpDistribution z;
  for (int sd = 0; sd < 2; ++sd)
    if (soles[std::size_t(sd)]) z.cop[std::size_t(sd)] = soles[std::size_t(sd)]->project(p_d);
  if (!soles[1]) {
    z.alpha = 1;
  } else if (!soles[0]) {
    z.alpha = 0;
  } else {
    const double dr = (p_d - z.cop[0]).norm(), dl = (p_d - z.cop[1]).norm();
    z.alpha = dr + dl > 0 ? dl / (dr + dl) : 0.5;
  }
  return z;
}

void GroundReactionStabilizer::update(const Eigen::Vector2d& p_d, const std::array<const Polygon*, 2>& soles,
                                      const std::array<Eigen::Vector3d, 2>& sensor, const std::array<Wrench, 2>& raw,
                                      double sole_z) {
  const double b = primed_ ? dt_ / (g_.wrench_filter + dt_) : 1.0;
  for (std::size_t sd = 0; sd < 2; ++sd) {
    filtered_[sd].force += b * (raw[sd].force - filtered_[sd].force);
    filtered_[sd].torque += b * (raw[sd].torque - filtered_[sd].torque);
  }
  primed_ = true;
  const std::array<Wrench, 2>& wrench = filtered_;
  const ZmpDistribution z = distribute_zmp(p_d, soles);
  for (std::size_t sd = 0; sd < 2; ++sd) {
    Eigen::Vector2d& th = tilt_[sd];
    Eigen::Vector2d rate = Eigen::Vector2d::Zero();
    Eigen::Vector2d cop;
    const double fz = wrench[sd].force.z();
    const bool loaded = soles[sd] && fz >= g_.min_force && foot_zmp(wrench[sd], sensor[sd], sole_z, cop);
    if (loaded) {
      const Eigen::Vector2d m = g_.ankle_admittance * fz * (z.cop[sd] - cop);  // the moment error, times K_a
      rate = Eigen::Vector2d(-m.y(), m.x()) - th / g_.ankle_leak;
    } else {
      rate = -th / (soles[sd] ? g_.ankle_leak : 0.1 * g_.ankle_leak);
    }
    th += dt_ * rate;
    th = th.cwiseMax(-g_.max_tilt).cwiseMin(g_.max_tilt);
  }
  double rate = -delta_ / g_.force_leak;
  if (soles[0] && soles[1]) {
    const double fr = std::max(wrench[0].force.z(), 0.0), fl = std::max(wrench[1].force.z(), 0.0);
    rate += g_.force_admittance * ((2 * z.alpha - 1) * (fr + fl) - (fr - fl));
  }
  delta_ = std::clamp(delta_ + dt_ * rate, -g_.max_height_difference, g_.max_height_difference);
}

}  // namespace gaitkit::sim
