#pragma once
// Sensors as a real robot logs them: a 6-axis force/torque sensor per ankle (ground
// reaction of that foot expressed at a frame a height d above the sole), the base linear
// acceleration from an IMU; each channel with white noise, a constant bias and a pure
// delay. The measured ZMP from the two wrenches is the standard formula (Kajita et al.,
// "Introduction to Humanoid Robotics", Sec. 3.3):
//   p_x,i = (-tau_y,i - f_x,i d_i) / f_z,i + s_x,i,   p_y,i = (tau_x,i - f_y,i d_i) / f_z,i + s_y,i,
//   p = (p_R f_z,R + p_L f_z,L) / (f_z,R + f_z,L).
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <random>
#include <string>
#include <vector>

namespace gaitkit::sim {

struct Wrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  ///< about the sensor origin
};

/// The wrench at a sensor at `sensor` (world position) of a force `f` applied at the
/// centre of pressure `cop` on the ground.
Wrench wrench_at_sensor(const Eigen::Vector3d& f, const Eigen::Vector3d& cop, const Eigen::Vector3d& sensor);

/// The ZMP of one foot from its sensor wrench (sensor at world `sensor`, height d above
/// the sole plane z = sole_z). Returns false when f_z is too small to define it.
bool foot_zmp(const Wrench& w, const Eigen::Vector3d& sensor, double sole_z, Eigen::Vector2d& zmp);

/// The ZMP of both feet together (weighted by f_z) over the feet in `contact` (right,
/// left: a lifted foot's sensor reads only noise and must not count, whatever its f_z).
/// Returns false without contact.
bool measured_zmp(const Wrench& right, const Eigen::Vector3d& sensor_r, const Wrench& left,
                  const Eigen::Vector3d& sensor_l, double sole_z, Eigen::Vector2d& zmp,
                  std::array<bool, 2> contact = {true, true});

struct ChannelNoise {
  double std = 0;    ///< white noise standard deviation per component
  double bias = 0;   ///< constant bias per component
  double delay = 0;  ///< pure delay, s
};

/// A delayed, biased, noisy measurement channel of N components sampled every dt.
template <int N>
class Channel {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;
  Channel(const ChannelNoise& n, double dt, std::uint64_t seed)
      : noise_(n), ring_(std::size_t(std::llround(n.delay / dt)) + 1), rng_(seed) {}
  /// Pushes the true value, returns the measurement of the current tick: the value pushed
  /// delay/dt ticks ago (the first value until then).
  Vec measure(const Vec& truth) {
    if (!primed_) std::fill(ring_.begin(), ring_.end(), truth), primed_ = true;
    ring_[head_] = truth;
    head_ = (head_ + 1) % ring_.size();  // now the oldest entry (the value just pushed without delay)
    Vec v = ring_[head_];
    for (int i = 0; i < N; ++i) v(i) += noise_.bias + (noise_.std > 0 ? noise_.std * gauss_(rng_) : 0.0);
    return v;
  }

 private:
  ChannelNoise noise_;
  std::vector<Vec> ring_;  ///< the last delay/dt + 1 true values (fixed size: no allocation per tick)
  std::size_t head_ = 0;
  bool primed_ = false;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
};

/// Which acceleration the estimator (24) takes for the COG's: the IMU's (the paper: the
/// base's, which is the COG's only when the IMU sits at the COG and the legs do not move
/// relative to it) or the kinematic one, the IMU's plus the second derivative of the COG's
/// offset from the IMU from the joint encoders and the IMU orientation (the COG's own; its
/// noise is the IMU's). On the LIPM plant both are the COG's.
enum class ComAcceleration { Imu, Kinematic };
const char* to_string(ComAcceleration a);
/// "imu" or "kinematic"; InputError naming the value otherwise.
ComAcceleration com_acceleration_from_string(const std::string& s);

struct SensorSetup {
  ChannelNoise force{0, 0, 0};   ///< N
  ChannelNoise torque{0, 0, 0};  ///< N m
  ChannelNoise imu{0, 0, 0};     ///< m/s^2
  std::uint64_t seed = 1;
  ComAcceleration com_acceleration = ComAcceleration::Imu;  ///< what SensorReadings::imu holds
};

/// What a robot's sensors read at one control tick.
struct SensorReadings {
  Wrench right, left;                            ///< ankle F/T wrenches at the sensor frames, world axes
  /// base linear acceleration, gravity removed, m/s^2 (with ComAcceleration::Kinematic:
  /// the COG's from the IMU and the kinematics), the acceleration of (24)
  Eigen::Vector3d imu = Eigen::Vector3d::Zero();
  /// The robot's own COG estimate (on a robot: kinematics and base estimation), per axis.
  std::array<double, 2> com{}, com_velocity{};
};

/// The measurement channels of a biped: force and torque of each ankle F/T sensor and the
/// IMU, each with its own noise stream (seeds derived from SensorSetup::seed).
class SensorNoise {
 public:
  SensorNoise(const SensorSetup& s, double dt)
      : f_r_(s.force, dt, s.seed * 7 + 1), f_l_(s.force, dt, s.seed * 7 + 2), t_r_(s.torque, dt, s.seed * 7 + 3),
        t_l_(s.torque, dt, s.seed * 7 + 4), imu_(s.imu, dt, s.seed * 7 + 5) {}
  /// The readings of the true wrenches and base acceleration (COG estimate left alone).
  void measure(const Wrench& right, const Wrench& left, const Eigen::Vector3d& imu, SensorReadings& out) {
    out.right.force = f_r_.measure(right.force);
    out.right.torque = t_r_.measure(right.torque);
    out.left.force = f_l_.measure(left.force);
    out.left.torque = t_l_.measure(left.torque);
    out.imu = imu_.measure(imu);
  }

 private:
  Channel<3> f_r_, f_l_, t_r_, t_l_, imu_;
};

}  // namespace gaitkit::sim
