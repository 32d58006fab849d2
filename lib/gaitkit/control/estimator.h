#pragma once
// External-force estimation (Sec. V-A).
//   (24), ERRATA E10:  F_ext = M (xdd_B + g) - F_R - F_L,  g = (0, 0, +9.81) m/s^2
//   (minus the gravity-acceleration vector: standing still F_R + F_L = M g, F_ext = 0).
//   (25): first-order low-pass, cut-off g_LPF (rad/s); exact discrete form at period dt:
//   y += (1 - e^{-g_LPF dt}) (u - y).
#include <Eigen/Core>
#include <cmath>

namespace gaitkit::control {

/// (24) with ERRATA E10: base acceleration from the IMU, foot forces in the world frame.
inline Eigen::Vector3d external_force(double mass, const Eigen::Vector3d& base_acc, double gravity,
                                      const Eigen::Vector3d& f_right, const Eigen::Vector3d& f_left) {
  return mass * (base_acc + Eigen::Vector3d(0, 0, gravity)) - f_right - f_left;
}

/// (25), ERRATA E10: exact zero-order-hold discretisation of g/(s+g).
class LowPass {
 public:
  LowPass() = default;
  LowPass(double cutoff_radps, double dt) { set(cutoff_radps, dt); }
  void set(double cutoff_radps, double dt) { gain_ = 1.0 - std::exp(-cutoff_radps * dt); }
  void reset(const Eigen::Vector3d& y) { y_ = y; }
  const Eigen::Vector3d& update(const Eigen::Vector3d& u) {
    y_ += gain_ * (u - y_);
    return y_;
  }
  const Eigen::Vector3d& value() const { return y_; }
  double gain() const { return gain_; }

 private:
  double gain_ = 1.0;
  Eigen::Vector3d y_ = Eigen::Vector3d::Zero();
};

}  // namespace gaitkit::control
