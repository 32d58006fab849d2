#pragma once
// Where an instant lies in a walk's step cycle: the phase (SS, DS, REST) and how far
// into it, and the step cycle it belongs to: the one that began with the latest single
// support that started at or before it, on stance foot `step` (the index of the walk's
// steps, as a gaitkit.push/1 onset {"step": k, "fraction": f} and gait-sim sweep's
// --reference-step count them), cycle = that single support and the double support after it.
#include <optional>

#include "gaitkit/plan/plan.h"

namespace gaitkit::log {

struct StepCycle {
  plan::Phase phase = plan::Phase::Rest;
  double phase_fraction = 0;  ///< of the phase's duration, in [0, 1)
  /// The cycle: empty in a rest phase and before the first single support.
  std::optional<int> step;
  double cycle_time = 0;       ///< s since the start of that single support
  double cycle_fraction = 0;   ///< of single + the following double support
};

/// The step cycle at time t of the plan (clamped to the plan).
StepCycle step_cycle_at(const plan::Plan& plan, double t);

}  // namespace gaitkit::log
