#pragma once
// The MuJoCo model (MJCF) of a robot described from a URDF: what `gait-robot describe
// --mjcf` writes and the MuJoCo plant loads (mujoco_model.h).
//
// How it is made: the URDF text is edited (a floating joint "root" from a "world" link to
// the root link; <compiler fusestatic="false" inertiafromgeom="false">; visuals and mesh
// collisions removed), compiled by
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
//                 face on the sole plane, `sole_thickness` high, massless.
//   collisions    contype / conaffinity bits: 1 the world, 2 the right leg, 4 the left leg (a
//                 pair collides when either's contype has a bit of the other's conaffinity).
//                 World geoms (floor, terrain) 1 / 0. The soles and the other links' geoms (the
//                 URDF's box, cylinder and sphere collisions of torso, arms, head) 0 / 1: the
//                 world only. A leg is the links from the foot link up to, not including, the
//                 feet's lowest common ancestor (the pelvis); its foot the foot link and its
//                 subtree. Thigh and shank geoms: 2 / 5 (right), 4 / 3 (left): the world and the
//                 other leg; foot geoms (the foot link's collision shapes, which the sole stands
//                 for on the ground): 2 / 4, 4 / 2: the other leg only. So the legs collide with
//                 each other, never with their own leg (parent, child or any other link) nor the
//                 torso or arms (few candidate pairs: right x left leg geoms). A leg link whose
//                 URDF collision is a mesh (JVRC-1's; MuJoCo 2.2.2 reads no .dae) is approximated:
//                 the foot link by a box of the sole rectangle from the sole up to the ankle, a
//                 link between two leg joints by a capsule from its origin to the next leg joint
//                 of radius sqrt(I / m) (the thin-walled tube of the link's mass and inertia I
//                 about that segment: the least radius holding them); links whose next joint is
//                 within that radius (hip and ankle housings) get none. Pairs of opposite leg bodies whose geoms touch at the
//                 posture are excluded (<contact><exclude>; none on the HRP-2-class model or
//                 JVRC-1) and named in the header comment, as are the approximations.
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
// The header comment is well-formed XML (no "--" in it, which MuJoCo accepts and expat or
// libxml2 reject).
//
// Errors (InputError, one line): "<urdf>: --mjcf: ..." for a robot without an F/T sensor
// frame on each foot, an F/T frame not rigidly attached to its foot, feet on one chain, no
// IMU frame, a link named "world" or a joint named "root"; "<urdf>: MuJoCo: <message>" when MuJoCo rejects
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
