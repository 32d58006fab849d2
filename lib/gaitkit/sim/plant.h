#pragma once
// The plant behind the closed loop: the robot, or a model of it, that realises the walk.
//
// A plant owns the ground truth. It is reset to the start of a walk, told which walk to
// realise (again after every re-plan), advanced by one control period under a ZMP command
// and the external force acting, and answers what the robot's sensors read (two ankle
// wrenches, the IMU, the robot's own COG estimate) plus the truth for the log and the
// judge. The controller (closed_loop.h) sees only the readings.
//
// Timing of one control tick at t = k dt:
//   measure(F(t))      the sensors at t: the state at t, the ZMP realised over the last period
//   ... the controller decides ...
//   advance(cmd, F(t)) the period [t, t + dt) under the command and F(t) held
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "gaitkit/lipm/polynomial.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/sim/sensors.h"

namespace gaitkit::sim {

/// The truth of the plant, for the log and the judge (never for the controller).
struct GroundTruth {
  std::array<double, 2> x{}, v{};  ///< COG position and velocity now, m, m/s
  std::array<double, 2> a{};       ///< COG acceleration at the last measure(), m/s^2
  std::array<double, 2> zmp{};     ///< the ZMP realised over the last period, m
};

/// The ZMP command over one control period [t, t + dt) per axis: the value at t and its
/// course over the period as a polynomial of the local time (the ideal ZMP polynomial plus
/// the feedback ramp (5)); `held`: the value is held over the period (after the walk).
struct ZmpCommand {
  std::array<double, 2> p{};
  std::array<lipm::Poly, 2> over_period;
  bool held = false;
  /// The controller's ZMP equivalent of the estimated external force, p_F of (26)-(27)
  /// (ERRATA E11): the LIPM it assumes is x'' = w^2 (x - (p + p_F)). A plant that tracks a
  /// reference COG (the multibody robot) drives it with p + p_F, so that the reference moves
  /// with the push the controller sees instead of against it; the LIPM plant integrates the
  /// true force and ignores it.
  std::array<double, 2> p_F{};
};

/// The ZMP of one axis a plant realises over the period, given the command saturated to the
/// support polygon (p_sat): the command's own polynomial when the command lies inside the
/// support and is not held, else p_sat held over the period.
inline lipm::Poly realised_zmp(const ZmpCommand& cmd, int axis, double p_sat) {
  const std::size_t a = std::size_t(axis);
  if (!cmd.held && std::abs(p_sat - cmd.p[a]) <= 1e-12) return cmd.over_period[a];
  lipm::Poly held;
  held.c[0] = p_sat;
  return held;
}

class Plant {
 public:
  virtual ~Plant() = default;
  /// Back to t = 0 at the first state of `plan`, realising `walk`.
  virtual void reset(const plan::Footsteps& walk, const plan::Plan& plan) = 0;
  /// From now on the robot realises this walk (a reactive step moved steps ahead of it).
  /// A plant may keep references to `walk` and `plan` until the next follow() or reset():
  /// the caller keeps them alive and calls follow() again whenever it changes them.
  virtual void follow(const plan::Footsteps& walk, const plan::Plan& plan) = 0;
  /// The sensor readings at the current time with the external force `push` acting, N.
  virtual const SensorReadings& measure(const Eigen::Vector3d& push) = 0;
  /// Advances by one control period under the command, `push` held over the period.
  virtual void advance(const ZmpCommand& cmd, const Eigen::Vector3d& push) = 0;
  virtual const GroundTruth& truth() const = 0;
  /// "lipm", "mujoco": for the summary and the sidecar.
  virtual const char* name() const = 0;
  /// A physical fall the plant can tell (a multibody robot: a body other than the soles on
  /// the ground, or its legs touching each other), as a reason; the LIPM cannot fall physically.
  virtual std::optional<std::string> fallen() const { return std::nullopt; }
  /// An independent copy at the same state (a sweep finishes copies of one undisturbed
  /// start); it keeps realising the walk it was told to follow until the next follow().
  virtual std::unique_ptr<Plant> clone() const = 0;
  /// True when the plant is the LIPM the controller assumes, integrated exactly: the early
  /// stop's prediction of the rest of a run (early_stop.h) is exact only then.
  virtual bool is_exact_lipm() const { return false; }
};

}  // namespace gaitkit::sim
