#pragma once
// The robot model the other tools use (document gaitkit.robot/1, schemas/robot.schema.json):
// plain data, produced by describe() from a URDF (describe.h) or read from a document,
// possibly hand-written (robot_json.h: load_robot).
//
// Frames.
//   world      z up, the soles on z = 0 (see Leveling), origin midway between the two
//              foot origins, x and y of the robot's base after leveling (x forward, y left).
//   sole frame on the sole plane, z out of the sole (up when standing), x forward; placed
//              in its link by sole_xyz, sole_rpy.
//   foot origin the ankle (origin of the foot link) projected along the sole normal onto
//              the sole plane. Footstep positions and ZMP offsets are relative to it; in
//              the sole frame it is (ankle.x, ankle.y, 0).
// Support polygon (the selector bounds X_s, Y_s of Morisawa 2010 Sec. V-B, ERRATA E12):
//   bounds_x = offset.x -/+ length/2,  bounds_y = offset.y -/+ width/2, relative to the foot
//   origin in the sole axes, offset = rectangle centre - foot origin. A document may
//   narrow them (safety margin); they default to the rectangle.
// LIPM: omega = sqrt(gravity / com_height).
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gaitkit/plan/side.h"
#include "gaitkit/robot/posture.h"

namespace gaitkit::robot {

enum class Side { Right = 0, Left = 1 };
inline constexpr std::array<Side, 2> kSides{Side::Right, Side::Left};

const char* to_string(Side s);  ///< "right", "left"
inline std::size_t index(Side s) { return static_cast<std::size_t>(s); }
/// The robot's foot of a footstep side (an unspecified side counts as right, as in the
/// plan's layout, which alternates from the first step).
inline Side side_of(plan::Side s) { return s == plan::Side::Left ? Side::Left : Side::Right; }

using Interval = std::array<double, 2>;  ///< [lo, hi]

struct Foot {
  std::string link;                                  ///< URDF link carrying the sole ("" if hand-written)
  std::string sole_source;                           ///< "--sole", "rsdf:<file>#<surface>", "collision", ""
  Eigen::Vector3d sole_xyz = Eigen::Vector3d::Zero();  ///< sole frame in the link frame, m
  Eigen::Vector3d sole_rpy = Eigen::Vector3d::Zero();  ///< rad
  double length = 0;                                 ///< sole rectangle along the sole x axis, m
  double width = 0;                                  ///< along the sole y axis, m
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< rectangle centre in the sole frame, m
  Eigen::Vector3d ankle = Eigen::Vector3d::Zero();   ///< link origin in the sole frame; z = ankle height, m
  // Derived (filled by complete() when a document leaves them out):
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  ///< rectangle centre relative to the foot origin
  Interval bounds_x{0, 0}, bounds_y{0, 0};           ///< support polygon relative to the foot origin
  // At the posture (absent from a hand-written document):
  std::optional<Eigen::Vector3d> position;  ///< foot origin in the world, m
  std::optional<double> yaw;                ///< heading of the sole x axis in the world, rad

  double ankle_height() const { return ankle.z(); }
  /// The sole frame in the link frame.
  Eigen::Isometry3d sole_in_link() const;
};

/// A force/torque sensor frame (a URDF link, typically attached by a fixed joint).
struct FtSensor {
  std::string name;    ///< frame (link) name, e.g. "rfsensor"
  std::string parent;  ///< link it is attached to ("" if hand-written or unknown)
  std::optional<Side> foot;  ///< the foot it is mounted in, if any
  /// Sensor origin relative to the foot origin, sole axes (when on a foot), m.
  std::optional<Eigen::Vector3d> offset;
  double height = 0;   ///< above the sole plane: offset.z on a foot, else world z, m
  std::optional<Eigen::Vector3d> position;  ///< in the world at the posture, m
};

/// The inertial measurement unit frame, when the URDF has one.
struct Imu {
  std::string name;    ///< frame (link) name, e.g. "gsensor"
  std::string parent;  ///< link it is attached to
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< in the world at the posture, m
};

/// How the floating base was placed (see describe.h).
struct Leveling {
  static constexpr const char* kMethod = "mean-sole-normal";
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  ///< rotation applied to the root-link frame
  double angle = 0;                                 ///< rad
  std::array<double, 2> sole_tilt{0, 0};  ///< remaining angle of each sole normal to +z, rad [right, left]
  std::array<double, 2> sole_z{0, 0};     ///< height of each sole origin after leveling, m [right, left]
};

struct Robot {
  std::string name;  ///< URDF robot name, or the document's "name"
  std::string urdf;  ///< URDF file name it was made from ("" if hand-written)
  double gravity = 9.81;
  double mass = 0;                                ///< kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< whole-body COM in the world, m
  double com_height = 0;                          ///< above the sole plane, m (= com.z)
  double omega = 0;                               ///< sqrt(gravity / com_height), 1/s
  std::array<Foot, 2> feet;                       ///< indexed by index(Side)
  std::vector<FtSensor> ft_sensors;
  std::optional<Imu> imu;
  Posture posture;                    ///< joint values used (joints not listed: 0)
  std::optional<Leveling> leveling;   ///< absent if hand-written
  std::optional<double> step_cycle;   ///< nominal step cycle of the walking pattern, s
  std::optional<double> max_step;     ///< reach: longest step (stance to landing foot, horizontal), m
  // Kinematic step limits, in the frame of the foot stepped from (react/step_limits.h):
  std::optional<double> min_step_width;   ///< lateral distance of the landing foot at least, m (default: from the soles)
  std::optional<double> max_step_length;  ///< |forward / backward distance| at most, m
  std::optional<double> max_step_width;   ///< lateral distance at most, m

  const Foot& foot(Side s) const { return feet[index(s)]; }
  Foot& foot(Side s) { return feet[index(s)]; }
  /// The first force sensor mounted in foot `s`, or nullptr.
  const FtSensor* ft_sensor(Side s) const;
};

/// sqrt(gravity / com_height).
double lipm_omega(double gravity, double com_height);

/// The support bounds of the sole rectangle relative to the foot origin.
std::pair<Interval, Interval> rectangle_bounds(const Foot& f);

/// Fills the derived fields of a foot: offset from center and ankle, and (when
/// `bounds_known` is false for that foot) the bounds from the rectangle.
void complete_foot(Foot& f, bool bounds_known);

}  // namespace gaitkit::robot
