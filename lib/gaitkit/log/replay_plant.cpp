#include "gaitkit/log/replay_plant.h"

namespace gaitkit::log {

using fit::Sig;

ReplayPlant::ReplayPlant(const fit::Log& log, const std::string& who) : log_(log) {
  const Sig w[2][6] = {{Sig::rf_fx, Sig::rf_fy, Sig::rf_fz, Sig::rf_tx, Sig::rf_ty, Sig::rf_tz},
                       {Sig::lf_fx, Sig::lf_fy, Sig::lf_fz, Sig::lf_tx, Sig::lf_ty, Sig::lf_tz}};
  const std::string sensors = who + " (the controller's sensors)";
  for (int sd = 0; sd < 2; ++sd)
    for (int i = 0; i < 6; ++i) wrench_[sd][i] = &log.require(w[sd][i], sensors);
  const Sig imu[3] = {Sig::imu_ax, Sig::imu_ay, Sig::imu_az};
  for (int i = 0; i < 3; ++i) imu_[i] = &log.require(imu[i], sensors);
  const Sig X[2] = {Sig::xdis_x, Sig::xdis_y}, V[2] = {Sig::xdotdis_x, Sig::xdotdis_y};
  const Sig I[2] = {Sig::ideal_com_x, Sig::ideal_com_y}, IV[2] = {Sig::ideal_com_vx, Sig::ideal_com_vy};
  const Sig C[2] = {Sig::com_x, Sig::com_y}, CV[2] = {Sig::com_vx, Sig::com_vy};
  const Sig Z[2] = {Sig::zmp_x, Sig::zmp_y};
  const std::size_t n = log.rows;
  // the estimate and the truth of one axis: x_dis + ideal (the controller's), else the com signal
  auto one = [&](std::vector<double>& est, std::vector<double>& tru, Sig dis, Sig ideal, Sig com, const char* what) {
    est.resize(n);
    const bool from_dis = log.usable(dis) && log.usable(ideal);
    if (from_dis) {
      for (std::size_t k = 0; k < n; ++k) est[k] = log[dis][k] + log[ideal][k];
    } else {
      const auto& c = log.require(com, who + " (the robot's " + what + " estimate; or map " +
                                           fit::signal_info(dis).name + " and " + fit::signal_info(ideal).name + ")");
      est = c;
    }
    tru = log.usable(com) ? log[com] : est;
  };
  for (int a = 0; a < 2; ++a) {
    one(x_[a], truth_x_[a], X[a], I[a], C[a], "COG");
    one(v_[a], truth_v_[a], V[a], IV[a], CV[a], "COG velocity");
    if (log.usable(Z[a])) zmp_[a] = &log[Z[a]];
  }
}

void ReplayPlant::load(std::size_t k) {
  const std::size_t r = std::min(k, log_.rows - 1);  // held after the last row
  sim::Wrench* out[2] = {&readings_.right, &readings_.left};
  for (int sd = 0; sd < 2; ++sd)
    for (int i = 0; i < 3; ++i) {
      out[sd]->force(i) = (*wrench_[sd][i])[r];
      out[sd]->torque(i) = (*wrench_[sd][3 + i])[r];
    }
  for (int i = 0; i < 3; ++i) readings_.imu(i) = (*imu_[i])[r];
  for (int a = 0; a < 2; ++a) {
    readings_.com[a] = x_[a][r];
    readings_.com_velocity[a] = v_[a][r];
    truth_.x[a] = truth_x_[a][r];
    truth_.v[a] = truth_v_[a][r];
    truth_.a[a] = 0;
    truth_.zmp[a] = zmp_[a] ? (*zmp_[a])[r] : 0.0;
  }
}

void ReplayPlant::reset(const plan::Footsteps&, const plan::Plan&) {
  row_ = 0;
  replans_.clear();
  load(0);
}

void ReplayPlant::follow(const plan::Footsteps& walk, const plan::Plan&) { replans_.push_back({row_, walk}); }

const sim::SensorReadings& ReplayPlant::measure(const Eigen::Vector3d&) {
  load(row_);
  return readings_;
}

void ReplayPlant::advance(const sim::ZmpCommand&, const Eigen::Vector3d&) { ++row_; }

}  // namespace gaitkit::log
