#pragma once
// One control tick of the closed loop as it is logged (log_format.h lists its columns).
#include <Eigen/Core>
#include <array>

#include "gaitkit/plan/layout.h"
#include "gaitkit/sim/sensors.h"

namespace gaitkit::sim {

struct Tick {
  double t = 0;
  plan::Phase phase = plan::Phase::Rest;
  int step = -1;
  std::array<double, 2> ideal_x{}, ideal_v{}, ideal_p{};
  /// Ground truth: COG position, velocity, acceleration; the realised ZMP over [t, t + dt).
  std::array<double, 2> x{}, v{}, a{}, p{};
  std::array<double, 2> p_cmd{}, p_meas{};
  Wrench right, left;
  Eigen::Vector3d imu = Eigen::Vector3d::Zero(), push = Eigen::Vector3d::Zero();
  Eigen::Vector3d fext_raw = Eigen::Vector3d::Zero(), fext = Eigen::Vector3d::Zero();
  std::array<double, 2> p_dis{}, x_dis{}, xdot_dis{}, z_dis{}, selector{}, alpha{};
  int target_step = -1;
  std::array<double, 2> target{};
};

}  // namespace gaitkit::sim
