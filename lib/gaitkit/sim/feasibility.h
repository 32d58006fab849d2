#pragma once
// Is a walk physically possible on a robot? What every tool that writes a walk or a
// trajectory checks before the user plots it (gait-plan, gait-react, gait-sim run):
//
//   zmp-outside-support  the plan's ZMP leaves the support polygon of the feet on the
//                        ground (contact.h: one sole in SS, the hull of both in DS and rest):
//                        sampled every sample_period in every segment; reported per segment
//                        with the interval, the worst instant and by how far;
//   crossing             two consecutive feet of opposite sides on the wrong side of each
//                        other: the left foot not on the left (+y) of the right one in the
//                        frame of the earlier foot (position and yaw);
//   overlap              the soles of two consecutive feet (on the ground together in the
//                        DS between them) intersect: the penetration depth;
//   reach                a landing foot farther than max_step (horizontal distance) from the
//                        foot it steps from;
//   step-limit           the robot's kinematic step limits (react/step_limits.h), in the frame
//                        of the earlier foot: a landing foot of the other side closer beside it
//                        than min_step_width (but on its own side: else crossing), farther to
//                        the side than max_step_width, or farther forward or backward than
//                        max_step_length. (The reactive steps keep these and the overlap as
//                        constraints, so a walk they modify passes.)
//
// Soles: the robot's sole rectangles (robot.h, yawed with the steps); without a robot,
// the default sole 0.24 x 0.14 m (the HRP-2 class sole of data/robots/robot.json) centred
// on the step position. Reach: max_step from the caller (--max-step), else the robot's
// "max_step"; neither: not checked (the block says so).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "gaitkit/io/json.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/react/step_limits.h"
#include "gaitkit/robot/robot.h"

namespace gaitkit::sim {

inline constexpr double kDefaultSoleLength = 0.24, kDefaultSoleWidth = 0.14;  ///< m

enum class ViolationKind { ZmpOutsideSupport, Crossing, Overlap, Reach, StepLimit };
/// "zmp-outside-support", "crossing", "overlap", "reach", "step-limit"
const char* to_string(ViolationKind k);

struct Violation {
  ViolationKind kind = ViolationKind::ZmpOutsideSupport;
  std::vector<int> steps;     ///< the steps concerned (the feet on the ground, or the pair)
  double amount = 0;          ///< m: ZMP distance outside, wrong-side distance, overlap depth, step length or width
  std::string limit;          ///< step-limit: "min_step_width", "max_step_width" or "max_step_length"
  double limit_value = 0;     ///< step-limit: the limit, m
  // ZMP only: the segment's phase, the interval outside and the worst instant and point
  plan::Phase phase = plan::Phase::SS;
  double t_start = 0, t_end = 0, t_worst = 0;
  Eigen::Vector2d zmp = Eigen::Vector2d::Zero();
  std::string message;  ///< one line in the words of the domain
};

struct FeasibilityOptions {
  const robot::Robot* robot = nullptr;  ///< soles (and max_step); nullptr: the default sole
  std::string robot_source;             ///< for the block: where the soles come from
  std::optional<double> max_step;       ///< overrides the robot's max_step, m
  double sample_period = 0.001;         ///< ZMP sampling, s
  double tolerance = 1e-6;              ///< m, below which nothing is reported
  std::string context;                  ///< prefix of the messages, e.g. "after the reactive steps"
};

/// The robot of the default sole (a hand-written robot document with it): whose soles and
/// step limits a tool checks and keeps without --robot.
const robot::Robot& default_sole_robot();

/// The options of a tool's check: the robot (nullptr: the default sole) read from
/// `robot_file` (named in the block as io::source_name gives it) and the --max-step override.
FeasibilityOptions feasibility_options(const robot::Robot* robot, const std::string& robot_file,
                                       std::optional<double> max_step);

struct Feasibility {
  std::vector<Violation> violations;
  std::string soles;                ///< what the ZMP was checked against ("" when no plan was given)
  std::optional<double> max_step;   ///< the reach checked, m (nullopt: not checked)
  double min_step_width = 0;        ///< the step limits checked, m
  std::optional<double> max_step_width, max_step_length;
  bool feasible() const { return violations.empty(); }
};

/// Checks the steps of `walk` (crossing, overlap, reach) and, when `plan` is given (the
/// walk's plan, or a spliced one over the same steps), its ZMP against the support.
Feasibility check_feasibility(const plan::Footsteps& walk, const plan::Plan* plan, const FeasibilityOptions& opt);

/// {"feasible", "checked": {"zmp_support", "crossing", "overlap", "max_step_m"}, "violations": [...]}
/// (schemas/feasibility.schema.json).
io::Json feasibility_to_json(const Feasibility& f);

/// The tools' policy: strict, an InfeasibleError (exit 3, no output) naming the first
/// violation and how many there are; otherwise one warning per violation (at most 5, then
/// how many more) through io::warn. Nothing when feasible.
void report_feasibility(const Feasibility& f, bool strict);

/// What a tool does with a walk it writes: check_feasibility, report_feasibility, and the
/// block for its output document.
io::Json checked_feasibility(const plan::Footsteps& walk, const plan::Plan* plan, const FeasibilityOptions& opt,
                             bool strict);

}  // namespace gaitkit::sim
