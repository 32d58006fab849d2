#pragma once
// The footstep document gaitkit.footsteps/1 (schemas/footsteps.schema.json): plain data
// shared by every tool. Parsing validates against the schema, then semantically
// (durations, heights, step counts), naming the offending JSON path on error.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "gaitkit/io/json.h"

namespace gaitkit::plan {

enum class Side { Left, Right, Unspecified };
enum class StartPhase { Single, Double, Rest };

const char* to_string(Side s);
const char* to_string(StartPhase p);

struct Step {
  Side side = Side::Unspecified;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< sole origin [x, y, z], m
  double yaw = 0;                                       ///< heading about z, rad
  std::optional<double> single_support;  ///< duration of the SS phase on this foot
  std::optional<double> double_support;  ///< duration of the DS phase that lands on it
  /// Optional absolute bounds [lo, hi] per axis for gait-react's bounded QP.
  std::array<std::optional<std::array<double, 2>>, 2> bounds;
};

struct Timing {
  double single_support = 0;
  double double_support = 0;
  std::optional<double> rest_start, rest_end;  ///< required by rest plans
  std::optional<double> first;                 ///< overrides the first segment's duration
};

/// COG state [position, velocity] of one axis.
using AxisCom = Eigen::Vector2d;

struct Footsteps {
  double gravity = 9.81;
  std::optional<double> com_height;  ///< constant COG height above the ZMP, or ...
  std::vector<double> com_z;         ///< ... absolute COG height at each segment boundary
  Timing timing;
  Eigen::Vector3d zmp_ini = Eigen::Vector3d::Zero();  ///< ZMP offset at SS start, sole frame
  Eigen::Vector3d zmp_end = Eigen::Vector3d::Zero();  ///< ZMP offset at SS end, sole frame
  StartPhase phase = StartPhase::Rest;
  std::optional<std::array<AxisCom, 2>> start_com;  ///< per axis x, y at t = 0
  std::optional<Eigen::Vector2d> start_zmp;
  std::vector<Step> steps;
  io::Json document;  ///< the source document (unknown blocks such as "qp" round-trip)
  std::string source = "<footsteps>";  ///< for error messages
};

/// Parses and validates a gaitkit.footsteps/1 document (InputError on any problem).
Footsteps footsteps_from_document(const io::Document& doc);
/// Reads FILE or "-".
Footsteps load_footsteps(const std::string& path);
/// The document with steps, start and timing as in `f` (other blocks kept).
io::Json footsteps_to_json(const Footsteps& f);

/// Rotation about z by yaw (R_f of (15)-(16)).
Eigen::Matrix3d yaw_rotation(double yaw);

/// Minimum number of steps for a start phase (single 2, double 2, rest 3).
std::size_t min_steps(StartPhase p);

}  // namespace gaitkit::plan
