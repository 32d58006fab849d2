#pragma once
// The multibody plant: the robot's MuJoCo model (mujoco_model.h, written by `gait-robot
// describe --mjcf`) with real contact, F/T and IMU sensors, realising the controller's ZMP
// command and walk.
//
// How the robot realises the command (each control period):
//   reference COG  the LIPM driven by the commanded ZMP (the model ZMP) the robot can realise,
//                  x_r'' = w^2 (x_r - (p_sat + p_F)): p_sat the command saturated to the support
//                  polygon of the feet the walk has on the ground, p_F the controller's ZMP
//                  equivalent of the estimated push (26)-(27) (ZmpCommand::p_F), integrated
//                  exactly over the period (13); before each period the reference state is
//                  drawn to the robot's estimated COG state with the time constant
//                  reference_anchor / w (default 1/w). Why each, as measured on straight.json
//                  (combined, --com-acceleration kinematic): without p_F the reference is
//                  pushed against the push (the command moves the ZMP towards it) and a 10 N s
//                  push made the robot fall; without p_sat a command beyond the toe decelerates
//                  the reference by more than the foot can, and the COG tracking pulls the
//                  lag in with the foot on its edge; without the anchor the reference is an
//                  unstable LIPM integrated open loop beside the robot (the controller closes
//                  its loop on the robot's estimate, not on the reference): the two part by
//                  e^(w t) whenever the robot does not realise the command (a push, the sole's
//                  edge), and the COG tracking then fights the gap with the ZMP on the sole's
//                  edges. With the anchor at 1/w the error between reference and robot has the
//                  poles -1/tau +- w = {0, -2w}: its divergent component is held, not grown,
//                  the convergent one decays at 2w. Tracking (estimated COG vs plan, no push)
//                  1.34 -> 0.31 cm RMS; pushes recovered with feedback alone 10 -> 20 N s.
//                  Its height is the walk's COG height (com_z of the plan) through a critically
//                  damped filter of `height_bandwidth` (the plan's ramp is a velocity step);
//                  Driven also by minus 0.7 times the ZMP shift of the planned motion's
//                  angular momentum about the COG (momentum_compensation; update_momentum_zmp in
//                  the .cpp): the LIPM omits it, and the swinging leg moved the measured ZMP 4-5 cm
//                  ahead of the command at the start of each single support and behind it at
//                  the end;
//   stabiliser     the ground-reaction stabiliser of stabilizer.h (foot damping and foot force
//                  difference controls, Kajita et al. 2010) drives the measured ZMP to p_sat:
//                  it tilts the feet's orientation targets and shifts their heights;
//   feet           a foot in contact stays where the walk put it; a swinging foot moves from where
//                  it lifted off to its step's position over the single support (horizontal:
//                  a smooth cycloid-like blend, vertical: a sine arch of `swing_height`),
//                  landing flat; after a re-plan the rest of the swing starts again from where
//                  the foot is, towards the new position, in the time that is left;
//   whole-body IK  damped least squares on MuJoCo's Jacobians over the floating base and the leg
//                  joints: the COG (mj_jacSubtreeCom), both foot origins with their yaw (sites
//                  rf_/lf_foot_origin), the pelvis upright with the mean yaw of the feet; the
//                  joint solution is the position actuators' target (arms and torso held at the
//                  posture); one DLS step per control period from the last solution (resolved-rate);
//   sensors        ft_wrench and imu_acceleration of mujoco_model.h with gaitkit's noise, bias and
//                  delay; the COG estimate from the joint encoders and the IMU orientation
//                  (forward kinematics relative to a foot on the ground: leg odometry from the
//                  first foot, which stands where the walk says, from foot to foot),
//                  its velocity by differences.
// A push acts at the root body at the push height (xfrc_applied, with the moment of the
// offset). Ground truth for the log: the subtree COM of the root body and its velocity, the
// centre of pressure of the floor contacts. A physical fall is reported through fallen(),
// checked in this order after each step: "pelvis-drop" (the pelvis 0.15 m below its start),
// "body-contact" (a robot geom other than the soles touching the world: floor, terrain),
// "self-contact" (two robot geoms touching: in gait-robot's models the legs, e.g. a step
// across the stance foot; mjcf_export.h). The summary's fall_reason is that string.
#include <memory>
#include <optional>
#include <string>

#include "gaitkit/lipm/segment.h"
#include "gaitkit/robot/robot.h"
#include "gaitkit/sim/mujoco_model.h"
#include "gaitkit/sim/plant.h"
#include "gaitkit/sim/stabilizer.h"

namespace gaitkit::sim {

struct MujocoPlantOptions {
  double swing_height = 0.05;  ///< m, apex of the swing arch
  double swing_fraction = 1.0;  ///< the swing foot lands at this fraction of the single support
  int ik_iterations = 1;       ///< DLS iterations per control period, warm-started from the last solution (2: JVRC-1's solution alternated between two postures every period, its soles chattering at 500 Hz)
  double ik_damping = 1e-3;    ///< DLS damping lambda^2 (1e-2 slowed the swing foot of a reactive step: a 30 N s push the robot recovered made it fall)
  double push_height = 0;      ///< m above the sole plane; 0: at the root body's COM
  double servo_kd = 0;         ///< N m s/rad, extra D on the velocity error (explicit; the model's kv is implicit)
  double com_gain = 1.0;       ///< COG target = reference + com_gain (reference - estimate)
  double height_bandwidth = 10.0;  ///< rad/s, of the filter the plan's COG height is realised through
  double reference_anchor = 1.0;  ///< the reference COG state drawn to the estimate with time constant reference_anchor / omega (0: not anchored)
  /// The share of the planned motion's angular-momentum ZMP taken out of the reference's ZMP
  /// (0: none). 0.7: on stairs.json with the IMU's acceleration the whole of it (1.0) moved the
  /// COG 1.09 / 3.63 cm RMS / max off the plan (the target is 1 / 3 cm; 0.8: 0.91 / 3.09, 0.7:
  /// 0.71 / 2.31), while on straight.json 0.7 leaves the measured ZMP as close to the command as
  /// 1.0 (1.53 against 1.52 cm RMS, kinematic acceleration).
  double momentum_compensation = 0.7;
  /// The ground-reaction stabiliser (stabilizer.h), its admittances for ankle servos of
  /// kReferenceServoStiffness: the plant scales K_a and K_f by that over the stiffness of the
  /// model's ankle servos (the actuators nearest the soles; the stiffer of the two), so that the
  /// loops keep their bandwidth K_a k on a model with other servos.
  StabilizerGains stabilizer = default_stabilizer();
  static StabilizerGains default_stabilizer();
  static constexpr double kReferenceServoStiffness = 30000;  ///< N m/rad, gait-robot's export
};

class MujocoPlant final : public Plant {
 public:
  /// Loads the model (InputError "<model>: MuJoCo: ..." when it does not compile) with terrain
  /// boxes under the elevated steps of `walk`.
  MujocoPlant(const robot::Robot& robot, const std::string& model_path, const plan::Footsteps& walk, double dt,
              const SensorSetup& sensors, const MujocoPlantOptions& opt = {});
  ~MujocoPlant() override;
  void reset(const plan::Footsteps& walk, const plan::Plan& plan) override;
  void follow(const plan::Footsteps& walk, const plan::Plan& plan) override;
  const SensorReadings& measure(const Eigen::Vector3d& push) override;
  void advance(const ZmpCommand& cmd, const Eigen::Vector3d& push) override;
  const GroundTruth& truth() const override { return truth_; }
  const char* name() const override { return "mujoco"; }
  std::optional<std::string> fallen() const override;
  /// A copy at the same state sharing the compiled model (read-only; safe across threads).
  std::unique_ptr<Plant> clone() const override;

  const mjModel* model() const;
  const mjData* data() const;
  /// The stabiliser's gains as it runs them (scaled to the model's ankle servos).
  const StabilizerGains& stabilizer_gains() const;

 private:
  struct Impl;
  explicit MujocoPlant(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  GroundTruth truth_;
  SensorReadings readings_;
};

}  // namespace gaitkit::sim
