#pragma once
// The footstep document gaitkit.footsteps/1 (schemas/footsteps.schema.json): plain data
// shared by every tool. Parsing validates against the schema, then semantically
// (durations, heights, step counts), naming the offending JSON path on error.
//
// Footsteps holds what gaitkit interprets. What it does not (unknown top-level blocks such
// as "reaction" or a user's own, unknown keys of a step, the "qp" block as written) is kept
// by FootstepsDocument for a tool that writes the document back (gait-react -o, gait-plan
// --json), so that those blocks round-trip.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "gaitkit/io/json.h"
#include "gaitkit/plan/side.h"

namespace gaitkit::plan {

enum class StartPhase { Single, Double, Rest };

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
  /// "qp": {"weights"}: the diagonal of Q of the foot-placement QP, one per free step
  /// (react/placement.h); absent: not given. The count is checked by the placement.
  std::optional<std::vector<double>> qp_weights;
  std::string source = "<footsteps>";  ///< for error messages
};

/// A footstep document as read: the walk and the blocks gaitkit does not interpret.
struct FootstepsDocument {
  Footsteps walk;
  /// The source document without the fields `walk` holds: an object with the unknown
  /// top-level blocks, "qp" as written (its "weights" are also in walk.qp_weights) and
  /// "steps": one object per source step with its unknown keys. Only footsteps_to_json
  /// reads it.
  io::Json extra = io::Json::object();
};

/// Parses and validates a gaitkit.footsteps/1 document (InputError on any problem).
Footsteps footsteps_from_document(const io::Document& doc);
/// Same, keeping the blocks that round-trip.
FootstepsDocument footsteps_document(const io::Document& doc);
/// Reads FILE or "-".
Footsteps load_footsteps(const std::string& path);
FootstepsDocument load_footsteps_document(const std::string& path);
/// The document of `f`, over the blocks `extra` carries (FootstepsDocument::extra; step
/// i's unknown keys go to step i). Fields of `f` win; "qp" of `extra` is kept as written
/// where its weights are those of f.qp_weights.
io::Json footsteps_to_json(const Footsteps& f, const io::Json& extra = io::Json::object());

/// Rotation about z by yaw (R_f of (15)-(16)).
Eigen::Matrix3d yaw_rotation(double yaw);

/// Minimum number of steps for a start phase (single 2, double 2, rest 3).
std::size_t min_steps(StartPhase p);

}  // namespace gaitkit::plan
