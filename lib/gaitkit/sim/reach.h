#pragma once
// The reactive step within the kinematic reach. The step that takes the whole shift may
// not exist: the placement bounds (PlacementOptions::max_deviation about the walk before
// any reaction) leave no foot placement that meets the terminal condition, or the QP is
// singular. Then the step takes the largest share s of the shift for which it exists
// (bisection on s in [0, 1], 8 halvings: s within 1/256), and the feedback keeps the rest.
#include <array>
#include <optional>

#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/react/push_reaction.h"

namespace gaitkit::sim {

/// The reactive step (footsteps and re-planned trajectory, react::reactive_step) for the
/// shift, or for the largest feasible share of it; nullopt when no share is feasible.
std::optional<react::PushReaction> reactive_step_within_reach(const plan::Footsteps& walk, const plan::Plan& plan,
                                                              double t, const std::array<Eigen::Vector2d, 2>& shift,
                                                              const react::PushReactionOptions& opt);

/// react::select_push, then the reactive step within reach for its shift: the largest
/// feasible share, or, when none is, the walk unchanged (stepped false, share 0, the
/// trajectory the plan), as the closed loop does.
react::PushReaction react_to_push_within_reach(const plan::Footsteps& walk, const plan::Plan& plan, double t,
                                               const react::EstimatedPush& push, const react::PushReactionOptions& opt);

}  // namespace gaitkit::sim
