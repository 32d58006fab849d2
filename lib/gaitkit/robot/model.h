#pragma once
// The kinematic tree of a robot as plain data: links with their mass and centre of mass,
// joints with their origin, axis, limits and mimic relation, and box collision shapes
// (the only geometry gaitkit uses: a box under a foot is a sole). It is filled by the URDF
// front end (urdf.h) and used by the forward kinematics (kinematics.h); nothing here
// depends on urdfdom, so the public headers stay free of it.
//
// Conventions are those of URDF: a joint's frame is `origin` in its parent link's frame,
// the child link's frame is the joint frame moved by the joint motion; rpy = roll, pitch,
// yaw about fixed x, y, z, i.e. R = Rz(yaw) Ry(pitch) Rx(roll).
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gaitkit::robot {

enum class JointType { Fixed, Revolute, Continuous, Prismatic, Floating, Planar };

/// "fixed", "revolute", ... (the URDF spelling).
const char* to_string(JointType t);

/// A joint that follows another: q = multiplier * q_master + offset.
struct Mimic {
  std::string joint;
  double multiplier = 1;
  double offset = 0;
};

/// A box collision shape: `xyz`, `rpy` place the box centre in the link frame.
struct BoxShape {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< full edge lengths along the box x, y, z
};

struct Link {
  std::string name;
  double mass = 0;                                   ///< kg (0 without <inertial>)
  Eigen::Vector3d com = Eigen::Vector3d::Zero();     ///< centre of mass in the link frame, m
  std::vector<BoxShape> boxes;                       ///< box collision shapes
  int parent_joint = -1;                             ///< -1 for the root link
  std::vector<int> child_joints;
};

struct Joint {
  std::string name;
  JointType type = JointType::Fixed;
  int parent = -1;  ///< parent link index
  int child = -1;   ///< child link index
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< joint frame in the parent link frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();           ///< unit axis in the joint frame
  std::optional<double> lower, upper;                        ///< position limits (rad or m)
  std::optional<double> effort;                              ///< URDF <limit effort> (N m or N), when positive
  std::optional<Mimic> mimic;
  bool movable() const {
    return type == JointType::Revolute || type == JointType::Continuous || type == JointType::Prismatic;
  }
};

struct Model {
  std::string name;    ///< the URDF <robot name>
  std::string source;  ///< file the model was read from, for messages
  std::vector<Link> links;
  std::vector<Joint> joints;
  int root = -1;                 ///< root link index
  std::vector<int> joint_order;  ///< every joint, parents before children (set by finalize())

  int find_link(std::string_view name) const;   ///< -1 when absent
  int find_joint(std::string_view name) const;  ///< -1 when absent
  /// Sum of the link masses, kg.
  double total_mass() const;
  /// Whether `ancestor` is `link` or one of its ancestors.
  bool is_ancestor_or_self(int ancestor, int link) const;
  /// Links the parent/child indices and computes `root` and `joint_order`. Throws
  /// InputError "<source>: ..." for a tree that is not one (several roots, a cycle).
  void finalize();
};

/// The URDF pose (xyz, rpy) as a transform.
Eigen::Isometry3d pose_from_xyz_rpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);

/// Roll, pitch, yaw of a rotation (inverse of the rotation part of pose_from_xyz_rpy),
/// pitch in [-pi/2, pi/2].
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& r);

}  // namespace gaitkit::robot
