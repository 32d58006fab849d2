#pragma once
// The ground-reaction stabiliser of the multibody plant: the measured ZMP made to follow the
// commanded one on a position-controlled robot, by the foot damping (ankle admittance) and
// foot force difference controls of Kajita et al., "Biped walking stabilization based on
// linear inverted pendulum tracking", IROS 2010, Sec. IV.
//
// The desired ZMP p_d (the command, saturated to the support polygon) is split between the
// feet on the ground (distribute): in single support the stance foot takes it all; in
// double support p_d is written as alpha p_R + (1 - alpha) p_L with p_R, p_L the points of
// the right and left soles closest to p_d (each foot's desired centre of pressure) and the
// right foot's share alpha = |p_d - p_L| / (|p_d - p_R| + |p_d - p_L|) (1 inside the right
// sole, 0 inside the left, Kajita's (8)-(10) with the soles' closest points).
//
// Foot damping control: each foot in contact tilts its orientation target (roll and pitch
// about the world axes, added to the walk's flat, yawed foot) by the moment error of its
// centre of pressure,
//   theta_y' =  K_a f_z (p*_x - p_x) - theta_y / T_a,   theta_x' = -K_a f_z (p*_y - p_y) - theta_x / T_a,
// p the foot's centre of pressure from its F/T sensor (sensors.h foot_zmp), f_z its normal
// force: a foot pitched toe-down by the servo presses its toe (the centre of pressure moves
// forward), one rolled about +x presses its right edge. A position servo of stiffness k turns
// a target tilt into the ankle moment k theta, so the moment loop has the bandwidth K_a k; the
// leak T_a brings the foot back flat when there is no error to act on (and a lifted foot's
// tilt decays with T_a / 10 so that it lands flat).
//
// Foot force difference control (double support): the difference of the two feet's target
// heights, delta (right lowered by delta / 2, left raised by delta / 2), follows the error of
// the normal-force difference,
//   delta' = K_f ((2 alpha - 1)(f_R + f_L) - (f_R - f_L)) - delta / T_f,
// so that the feet carry the shares alpha, 1 - alpha; in single support delta decays with T_f.
#include <Eigen/Core>
#include <array>

#include "gaitkit/sim/sensors.h"
#include "gaitkit/sim/support.h"

namespace gaitkit::sim {

struct StabilizerGains {
  double ankle_admittance = 0;   ///< K_a, rad / (N m s); 0: no foot damping control
  double ankle_leak = 0.5;       ///< T_a, s
  double max_tilt = 0.1;         ///< rad, bound of each tilt component
  double force_admittance = 0;   ///< K_f, m / (N s); 0: no force difference control
  double force_leak = 0.5;       ///< T_f, s
  double max_height_difference = 0.03;  ///< m, bound of |delta|
  double wrench_filter = 0;      ///< s, time constant of the first-order filter of the F/T wrenches it reads (0: none)
  double min_force = 10;         ///< N: a foot loaded less has no centre of pressure to control
};

/// The desired ZMP split between the feet: each foot's desired centre of pressure and the
/// right foot's share of the normal force.
struct ZmpDistribution {
  std::array<Eigen::Vector2d, 2> cop{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};  ///< by robot::index(Side)
  double alpha = 0.5;  ///< the right foot's share
};

/// The split of p_d between the soles of the feet in contact (nullptr: not in contact; at
/// least one foot in contact).
ZmpDistribution distribute_zmp(const Eigen::Vector2d& p_d, const std::array<const Polygon*, 2>& soles);

class GroundReactionStabilizer {
 public:
  GroundReactionStabilizer(const StabilizerGains& g, double dt) : g_(g), dt_(dt) {}
  void reset() { tilt_ = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()}, delta_ = 0, primed_ = false; }
  /// One control period: p_d the desired ZMP, `soles` the soles of the feet the walk has on
  /// the ground (nullptr for a swinging foot), `sensor` the world positions of the F/T
  /// sensors, the wrenches they read, sole_z the sole plane's height.
  void update(const Eigen::Vector2d& p_d, const std::array<const Polygon*, 2>& soles,
              const std::array<Eigen::Vector3d, 2>& sensor, const std::array<Wrench, 2>& wrench, double sole_z);
  /// The tilt of a foot's orientation target, (roll about world x, pitch about world y), rad.
  const Eigen::Vector2d& tilt(int side) const { return tilt_[std::size_t(side)]; }
  /// The offset of a foot's target height, m.
  double height_offset(int side) const { return side == 0 ? -0.5 * delta_ : 0.5 * delta_; }
  const StabilizerGains& gains() const { return g_; }

 private:
  StabilizerGains g_;
  double dt_;
  std::array<Eigen::Vector2d, 2> tilt_{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  double delta_ = 0;
  std::array<Wrench, 2> filtered_;
  bool primed_ = false;
};

}  // namespace gaitkit::sim
