#pragma once
// A MuJoCo model of a robot (an MJCF written by `gait-robot describe --mjcf`, see
// mjcf_export.h for its contract) as the MuJoCo plant uses it: loading (with terrain boxes
// for elevated footsteps), the contract's elements resolved once by name, and the sensor
// readings in gaitkit's conventions.
//
// Conventions of the readings (world: z up, the floor plane z = 0):
//   ft_wrench       the ground reaction acting on the foot (Wrench of sensors.h): world axes,
//                   torque about the sensor site. MuJoCo's force/torque sensors give the
//                   force the parent body exerts on the sensor body's subtree, in the site
//                   frame; the wrench is minus that, rotated to the world. With the massless
//                   sole boxes below the sensor it equals the contact force on the sole.
//   imu_acceleration  R_imu * accelerometer + gravity: the linear acceleration of the IMU
//                   site in the world, gravity removed (0 at rest), as gaitkit's IMU column.
//   imu_orientation the imu site's orientation in the world (sensor imu_quat).
//   imu_angular_velocity  the gyro: angular velocity in the imu site frame, rad/s.
// MuJoCo computes sensors in mj_forward (the first stage of mj_step), so after mj_step the
// readings belong to the state before that step's integration; call mj_forward (or
// mj_step1) for the readings of the current state.
//
// Errors: InputError "<file>: MuJoCo: <MuJoCo's message>" for a file MuJoCo cannot load,
// "<file>: no <element> named 'X' (...)" for a missing contract element.
//
// The public header declares the MuJoCo types only (mjModel, mjData): include
// <mujoco/mujoco.h> to use them.
#include <Eigen/Geometry>
#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "gaitkit/plan/footsteps.h"
#include "gaitkit/robot/robot.h"
#include "gaitkit/sim/sensors.h"

struct mjModel_;
struct mjData_;
typedef struct mjModel_ mjModel;
typedef struct mjData_ mjData;

namespace gaitkit::sim {

struct MjModelDeleter {
  void operator()(mjModel* m) const;
};
struct MjDataDeleter {
  void operator()(mjData* d) const;
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

/// A box resting on the floor: world geom, same contact parameters as the floor.
struct TerrainBox {
  std::string name;                                     ///< geom name
  Eigen::Vector3d center = Eigen::Vector3d::Zero();     ///< m, world
  Eigen::Vector3d half_size = Eigen::Vector3d::Zero();  ///< m, along the box axes
  double yaw = 0;                                       ///< rad, about z
};

/// One box per step with z > 0 (named "step_<i>", i the step index): from the floor up to
/// the step's z (its top face), covering that foot's sole rectangle (robot.foot(side):
/// offset, length, width, turned by the step's yaw; both feet's when the side is
/// unspecified) with `margin` on every side. Small margins keep a box clear of the
/// neighbouring lower steps. InputError "<walk>: /steps/<i>: ..." for a step below the floor
/// (z < 0: the floor is a plane).
std::vector<TerrainBox> terrain_for_walk(const plan::Footsteps& walk, const robot::Robot& robot, double margin = 0.02);

struct SensorSlot {
  int id = -1;   ///< sensor id
  int adr = -1;  ///< first value in mjData::sensordata
  int dim = 0;
};

struct ActuatedJoint {
  int actuator = -1, joint = -1, qpos = -1, qvel = -1;  ///< ids and addresses
};

/// The contract's elements (mjcf_export.h), resolved once by name.
struct MujocoIndex {
  int root_body = -1, root_joint = -1, root_qpos = -1, root_qvel = -1;  ///< free joint "root"
  std::array<SensorSlot, 2> force, torque;  ///< rf_/lf_force, rf_/lf_torque, by robot::index(Side)
  SensorSlot imu_acc, imu_gyro, imu_quat;
  std::array<int, 2> sensor_site{-1, -1};  ///< rf_sensor, lf_sensor
  std::array<int, 2> sole_site{-1, -1};    ///< rf_sole_site, lf_sole_site
  std::array<int, 2> sole_geom{-1, -1};    ///< rf_sole, lf_sole
  std::array<int, 2> sensor_body{-1, -1};  ///< bodies of the sole geoms (the F/T sensor links)
  int imu_site = -1;
  int floor_geom = -1;
  int init_key = -1;                              ///< keyframe "init"
  std::map<std::string, ActuatedJoint> actuators;  ///< by joint (= actuator) name
  std::map<std::string, int> bodies;               ///< body ids by name (the URDF links)

  /// InputError naming the model when absent.
  const ActuatedJoint& actuator(const std::string& joint) const;
  int body(const std::string& name) const;
  std::string source;  ///< model file, for messages
};

/// Resolves every contract element of `m`; InputError "<source>: no ... named 'X'".
MujocoIndex index_mujoco_model(const mjModel* m, const std::string& source);

struct MujocoModel {
  MjModelPtr model;
  MujocoIndex index;
  std::string source;  ///< the file name, for messages
  /// New data at the keyframe "init" (qpos and ctrl of the posture), mj_forward done.
  MjDataPtr make_data() const;
};

/// Compiles an MJCF file, with `terrain` added to its worldbody, and resolves the index.
MujocoModel load_mujoco_model(const std::string& path, const std::vector<TerrainBox>& terrain = {});

/// The MJCF text with `terrain` appended to its <worldbody> as box geoms that take the
/// contact attributes of the geom named "floor". InputError "<path>: ..." for text that is not
/// XML or has no <worldbody> or floor geom.
std::string with_terrain(const std::string& mjcf, const std::string& path, const std::vector<TerrainBox>& terrain);

/// Compiles MJCF (or URDF) text; `path` names it in messages and gives the directory that
/// relative asset paths are resolved from. InputError "<path>: MuJoCo: <message>".
MjModelPtr compile_mujoco_text(const std::string& text, const std::string& path);

/// mj_resetDataKeyframe to "init", then mj_forward.
void reset_to_init(const mjModel* m, mjData* d, const MujocoIndex& index);

Wrench ft_wrench(const mjModel* m, const mjData* d, const MujocoIndex& index, robot::Side side);
/// World position of the F/T sensor site.
Eigen::Vector3d ft_sensor_position(const mjModel* m, const mjData* d, const MujocoIndex& index, robot::Side side);
Eigen::Vector3d imu_acceleration(const mjModel* m, const mjData* d, const MujocoIndex& index);
Eigen::Quaterniond imu_orientation(const mjModel* m, const mjData* d, const MujocoIndex& index);
Eigen::Vector3d imu_angular_velocity(const mjModel* m, const mjData* d, const MujocoIndex& index);

/// Contacts of one set of robot geoms with the world (floor, terrain boxes).
struct ContactPatch {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< total force on the robot, world, N
  Eigen::Vector3d cop = Eigen::Vector3d::Zero();    ///< f_z-weighted mean of the contact points (valid if points > 0 and force.z > 0)
  int points = 0;
};

struct FloorContacts {
  std::array<ContactPatch, 2> soles;  ///< rf_sole, lf_sole
  ContactPatch total;                 ///< every robot geom
  int other_points = 0;               ///< contacts of robot geoms other than the soles (a fall)
  int self_points = 0;                ///< contacts between two robot geoms (the legs; a fall)
};

/// The robot's contacts with the world geoms, from mj_contactForce (ground truth), and the
/// number of its contacts with itself.
FloorContacts floor_contacts(const mjModel* m, const mjData* d, const MujocoIndex& index);

}  // namespace gaitkit::sim
