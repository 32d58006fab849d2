#pragma once
#include <optional>
#include <string>

#include "gaitkit/io/output.h"
// Immediate modification of a walk (Sec. II, Fig. 2) with the analytic solver of
// reference [9]: from the COG state at time t, the rest-to-rest boundary-value problem
// is solved again over what remains of the walk. The free 4th-order ZMP coefficient sits
// in the remainder of the current segment (instead of rest_start) and in rest_end, so the
// closer a change is to t, the larger the ZMP excursion in the current segment.
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/plan.h"

namespace gaitkit::react {

/// Re-plans the rest walk `walk` (same timing as `previous`, the walk `current` was
/// planned from; `current` may itself be a spliced plan) from COG state `x_at` at time t.
/// The ZMP of the current segment starts from `current`'s ZMP value and velocity at t.
/// InputError if t is outside the walk or in its final rest segment, or if `walk` moves a
/// ZMP point of `previous` that was already used before t (messages start "t = ... s").
plan::Plan replan_from(const plan::Footsteps& walk, const plan::Footsteps& previous, const plan::Plan& current, double t,
                       const plan::ComState& x_at);

/// InputError "t = 20 s is outside the walk [0, 8.5)" unless t_begin <= t < t_end.
void check_inside_walk(const plan::Plan& plan, double t);

/// The time as messages write it ("2.5").
std::string format_time(double t);

/// `before` up to t followed by `after` (which starts at t): COG position and velocity are
/// continuous at t when `after` starts from `before`'s state there.
plan::Plan splice(const plan::Plan& before, double t, const plan::Plan& after);

/// One step changed: `--change K:x=..,y=..,z=..,yaw=..`.
struct StepChange {
  int step = -1;
  std::optional<double> x, y, z, yaw;
};
/// Parses "K:x=0.55,y=0.1" (InputError "step change 'TEXT': ..." on error).
StepChange parse_step_change(const std::string& text);
/// The walk with the change applied (InputError for an unknown step index).
plan::Footsteps apply_change(const plan::Footsteps& walk, const StepChange& change);

}  // namespace gaitkit::react

namespace gaitkit::react {

/// Immediate modification with preview control (Fig. 2, dashed): the preview controller
/// runs on the reference of `walk` until t, then continues from its state at t with the
/// reference of `changed`. Streams gait-plan's CSV (phases and COG height of `changed`'s
/// analytic plan). Sample times k dt.
void write_preview_modification_csv(const plan::Footsteps& walk, const plan::Footsteps& changed, double t, double dt,
                                    io::OutputFile& out);

}  // namespace gaitkit::react
