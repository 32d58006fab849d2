#pragma once
// The MuJoCo model (MJCF) of a robot described from a URDF: what `gait-robot describe
// --mjcf` writes and the MuJoCo plant loads (mujoco_model.h).
//
// How it is made: the URDF text is edited (a floating joint "root" from a "world" link to
// the root link; <compiler fusestatic="false" inertiafromgeom="false">; visuals, mesh
// collisions and every collision of the foot and F/T sensor links removed), compiled by
// MuJoCo's URDF reader, and the compiled model is written out as MJCF with every number at
// full precision (shortest round-trip text, not MuJoCo's 6-digit mj_saveLastXML), then
// compiled again and checked against gaitkit's reading of the URDF (mass to 1e-9
// relative, whole-body COM at the posture to 1e-6 m, soles on z = 0 as leveled).
//
// The contract (names are fixed; rf = right foot, lf = left foot):
//   root          free joint of the root link's body; qpos0 = the robot document's pose:
//                 root body at leveled_root_pose (describe.h: soles on z = 0, midpoint of
//                 the foot origins at x = y = 0), every joint at its posture value (the
//                 bodies are written at the posture and each joint's `ref` is its posture
//                 value, so qpos stays the URDF joint angle).
//   key "init"    qpos = qpos0, qvel = 0, ctrl = the posture's joint values: the state to
//                 reset to (mj_resetDataKeyframe; mj_resetData leaves ctrl = 0).
//   rf_sole, lf_sole   box geoms on the F/T sensor link bodies: the sole rectangle, bottom
//                 face on the sole plane, `sole_thickness` high, massless. Only they and the
//                 other robot collision geoms (the URDF's box, cylinder and sphere
//                 collisions of the other links) touch the world; robot geoms never collide
//                 with each other (robot geoms contype 0 conaffinity 1, world geoms contype
//                 1 conaffinity 0).
//   sites         rf_sensor, lf_sensor at the F/T sensor frames (link origins, link axes);
//                 rf_sole_site, lf_sole_site at the sole frames (sole axes: z out of the
//                 sole); rf_foot_origin, lf_foot_origin at the foot origins (robot.h, the
//                 points footstep positions refer to; sole axes); imu at the IMU frame.
//   sensors       rf_force, rf_torque, lf_force, lf_torque (force/torque at rf_/lf_sensor,
//                 MuJoCo's convention: site frame, the force of the parent on the sensor
//                 body's subtree; sim::ft_wrench gives gaitkit's), imu_acc (accelerometer),
//                 imu_gyro (gyro), imu_quat (framequat of the imu site).
//   floor         plane geom on z = 0.
//   actuators     one PD servo (general actuator, force kp (u - q) - kv q') per moving,
//                 non-mimic URDF joint, named as the joint: kp, kv, ctrlrange = the URDF limits, forcerange = +-effort
//                 (forcelimited) when the URDF gives an effort or MjcfOptions::effort (gait-robot
//                 describe --effort) replaces it. Mimic joints follow their
//                 master through an equality constraint.
//   joints        damping and armature on every hinge/slide joint; ranges = URDF limits.
//   option        timestep, implicit integrator (servo kv and joint damping implicit),
//                 pyramidal friction cones, gravity -robot.gravity z.
//   contacts      condim 3, friction (sliding) 1, torsional 0.005, rolling 0.0001,
//                 solref 0.02 1, solimp 0.9 0.95 0.001 (MuJoCo's defaults).
//
// Errors (InputError, one line): "<urdf>: --mjcf: ..." for a robot without an F/T sensor
// frame on each foot, an F/T frame not rigidly attached to its foot, no IMU frame, a link
// named "world" or a joint named "root"; "<urdf>: MuJoCo: <message>" when MuJoCo rejects
// the URDF; "<urdf>: MuJoCo reads ..." when its reading differs from gaitkit's.
#include <string>
#include <utility>
#include <vector>

#include "gaitkit/robot/model.h"
#include "gaitkit/robot/robot.h"

namespace gaitkit::sim {

struct MjcfOptions {
  /// How the model was made, recorded in the file (the command line).
  std::string command;
  double kp = 30000;           ///< position gain, N m/rad (N/m), every actuator
  double kv = 400;             ///< servo velocity gain, N m s/rad, every actuator
  double damping = 10;         ///< joint damping (gear friction), N m s/rad, every hinge/slide joint
  double armature = 0.1;       ///< kg m^2, every hinge/slide joint
  double sole_thickness = 0.02;  ///< m
  double timestep = 0.001;     ///< s
  /// Force limits replacing the URDF's efforts, in order (the last match wins): a joint name
  /// or a glob (fnmatch: *, ?, [...]) and the limit, N m (N for a prismatic joint). A pattern
  /// that matches no actuated joint is an InputError.
  std::vector<std::pair<std::string, double>> effort;
};

/// "JOINT=LIMIT" (gait-robot describe --effort) as an MjcfOptions::effort entry; InputError
/// naming the flag unless JOINT is non-empty and LIMIT a positive finite number.
std::pair<std::string, double> parse_effort_override(const std::string& text);

/// The MJCF text of `robot` (a describe() result of `model`, which was parsed from
/// `urdf_text`).
std::string mjcf_from_urdf(const std::string& urdf_text, const robot::Model& model, const robot::Robot& robot,
                           const MjcfOptions& options = {});

/// The gaitkit version recorded in generated files ("0.1.0").
const char* gaitkit_version();

}  // namespace gaitkit::sim
