#pragma once
// describe(): the Robot of a URDF model at a joint posture.
//
//  1. Forward kinematics at the posture (kinematics.h), poses relative to the root link.
//  2. Soles: two SoleSpecs (--sole, --sole-file, --foot from a box collision), or, when
//     none is given, the box collision shapes whose bottom faces are lowest at the posture
//     (they must lie on exactly two links, within 5 mm of each other).
//  3. Leveling (the floating base placement). A posture need not leave the soles parallel
//     to the root link: JVRC-1's half-sitting (hip -0.38, knee 0.72, ankle -0.33 rad) tilts
//     both soles by 0.01 rad. The whole body is therefore rotated by the smallest rotation
//     that turns the mean of the two sole normals into +z, then translated so that the
//     lower sole origin is at z = 0 and the midpoint of the two foot origins at x = y = 0.
//     When the two soles are parallel (as in any symmetric standing posture) both end up
//     exactly flat on z = 0; otherwise the remaining tilt and height of each sole are
//     reported (Leveling::sole_tilt, sole_z) rather than hidden.
//  4. Sides: the foot with the larger world y is the left one.
//  5. Mass = sum of the link masses; COM = mass-weighted link COMs, in the world;
//     com_height = com.z; omega = sqrt(gravity / com_height).
//  6. F/T sensor frames (--ft, or else the links rigidly attached to a foot link whose name
//     contains "sensor", "force" or an "ft" word): position, foot, offset from the foot
//     origin and height above the sole. IMU frame (--imu, or else a link named gsensor,
//     imu, imu_link, imu_frame, accelerometer, or containing "imu").
//
// Errors (InputError, exit code 2 in the tool), one line each:
//   "<urdf>: --sole: no link named 'X'"  (also --foot, --ft, --imu)
//   "<rsdf>: planar_surface 'S': no link named 'X' in <urdf>"
//   "<urdf>: --foot: link 'X' has no box collision geometry"
//   "<posture>: /joints/J: no joint named 'J' in <urdf>"  (and the checks of joint_values)
//   "<urdf>: total mass is zero (no link has an <inertial> with a positive <mass>)"
#include <optional>
#include <string>
#include <vector>

#include "gaitkit/robot/model.h"
#include "gaitkit/robot/posture.h"
#include "gaitkit/robot/robot.h"
#include "gaitkit/robot/sole.h"

namespace gaitkit::robot {

struct DescribeOptions {
  Posture posture;                       ///< default: every joint at 0
  std::vector<SoleSpec> soles;           ///< from --sole / --sole-file
  std::vector<std::string> foot_links;   ///< --foot: the sole from the link's box collision
  std::vector<std::string> ft_links;     ///< --ft; empty: detect on the feet
  std::optional<std::string> imu_link;   ///< --imu; absent: detect by name
  double gravity = 9.81;
  std::optional<double> step_cycle;      ///< recorded as given
};

Robot describe(const Model& model, const DescribeOptions& options);

/// The pose of the root link in the world of `robot` (a describe() result of `model`):
/// the leveling rotation, and the translation that puts the right foot origin at its
/// recorded position. InputError when the robot has no leveling or foot positions (a
/// hand-written document) or names a foot link `model` does not have.
Eigen::Isometry3d leveled_root_pose(const Model& model, const Robot& robot);

/// The file name without directories (documents record sources location-independently).
std::string base_name(const std::string& path);

}  // namespace gaitkit::robot
