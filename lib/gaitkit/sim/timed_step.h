#pragma once
// The timing strategy's reactive step (react/step_timing.h): the reactive step of the
// current timing, then, in single support, the remaining single-support time chosen for
// its cost and the reactive step again on the walk with that timing. One code path for
// gait-sim's controller (--strategy timing) and gait-react --push ... --timing.
//
// The walk with the new timing: its feet first move by what the new timing asks of the
// undisturbed walk (the window solutions from the ideal state under the new and under the
// current timing differ: the walk's feet fit its own timing only; locked feet stay), then
// the reactive step on it from the disturbed state, as combined does. The lock holds a
// step's position, not its time: a step landing within `lock` of t under the new timing
// may land sooner but not elsewhere.
#include <array>
#include <optional>
#include <vector>

#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/react/push_reaction.h"
#include "gaitkit/react/step_timing.h"

namespace gaitkit::sim {

struct StepTimingContext {
  double dt = 0;     ///< s: control period (the new timing is a whole number of periods)
  double lock = 0;   ///< s before landing in which a step's position cannot change
  int window = 3;    ///< free steps of the reactive window
  std::vector<double> single_support0;  ///< the walk's own single support per step, s (0: none)
  react::TimingLimits limits;
};

/// The single-support duration of each step in `plan` (0 for a step without one).
std::vector<double> single_support_durations(const plan::Plan& plan, std::size_t n_steps);

struct TimedStep {
  react::TimingChange change;               ///< what the timing did (change.changed false: nothing)
  std::optional<react::PushReaction> step;  ///< the reactive step with the new timing, when one exists
};

/// In single support (with a segment after it) at t: the timing choice for the reactive
/// step `r` of the current timing (nullopt: none feasible; then the soonest landing is
/// preferred) and, when the timing changes, the reactive step with it (within the reach,
/// sim/reach.h; opt.locked is recomputed from ctx.lock). nullopt outside single support.
/// `ideal` is the plan's state at t (plan.at(t)), `shift` the reactive step's.
std::optional<TimedStep> adapt_step_timing(const plan::Footsteps& walk, const plan::Plan& plan, double t,
                                           const plan::PlanState& ideal, const std::array<Eigen::Vector2d, 2>& shift,
                                           const react::PushReactionOptions& opt,
                                           const std::optional<react::PushReaction>& r, const StepTimingContext& ctx);

/// gait-react --push ... --timing: react::react_to_push (opt.locked as given), then in
/// single support the timing choice for its step; the result's `timing` says what it did
/// (changed false: the current timing stayed, also when no step exists at the new one).
react::PushReaction react_to_push_timed(const plan::Footsteps& walk, const plan::Plan& plan, double t,
                                        const react::EstimatedPush& push, const react::PushReactionOptions& opt,
                                        const StepTimingContext& ctx);

/// The steps whose landing time (sim::landing_times) is less than `lock` after t: the swing
/// foot lock, one rule for the controller and the timing strategy.
std::vector<int> locked_steps(const std::vector<double>& landing, double t, double lock);

}  // namespace gaitkit::sim
