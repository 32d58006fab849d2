#pragma once
// Forward kinematics and mass properties of a Model (Eigen transforms).
//
//   T_child = T_parent * origin * M(q),
//   M(q) = Rot(axis, q)        revolute, continuous
//        = Trans(q * axis)     prismatic
//        = I                   fixed (and floating/planar, which take no value here)
//   mass = sum m_i,   com = sum m_i T_i c_i / mass   (c_i: link COM in the link frame)
//
// Poses are relative to the root link; placing the root in the world is the caller's
// business (describe.h levels the robot on its soles).
#include <Eigen/Geometry>
#include <vector>

#include "gaitkit/robot/model.h"
#include "gaitkit/robot/posture.h"

namespace gaitkit::robot {

/// One value per Model::joints entry (0 for joints without a degree of freedom).
using JointValues = std::vector<double>;

/// Joint values of `posture` for `model`: zero by default, mimic joints follow their master.
/// InputError "<posture source>: /joints/<name>: ..." for a joint the model does not have,
/// a fixed/floating/planar joint, a value outside the joint limits, or a mimic joint given a
/// value inconsistent with its master; "<model source>: ..." for a broken mimic relation.
JointValues joint_values(const Model& model, const Posture& posture);

/// The joint motion M(q) (see the header comment).
Eigen::Isometry3d joint_motion(const Joint& joint, double q);

/// Pose of every link relative to the root link (index-aligned with Model::links).
std::vector<Eigen::Isometry3d> forward_kinematics(const Model& model, const JointValues& q);

struct MassProperties {
  double mass = 0;                               ///< kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< in the frame of the poses; zero when mass is 0
};

/// Total mass and whole-body centre of mass for the given link poses.
MassProperties mass_properties(const Model& model, const std::vector<Eigen::Isometry3d>& link_poses);

}  // namespace gaitkit::robot
