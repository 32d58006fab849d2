#pragma once
// Plan documents (gaitkit.plan/1, schemas/plan.schema.json) and the trajectory CSV shared
// by gait-plan, gait-react and gait-sim.
#include <functional>
#include <string>

#include "gaitkit/io/json.h"
#include "gaitkit/io/output.h"
#include "gaitkit/plan/plan.h"

namespace gaitkit::plan {

/// Header of the trajectory CSV (units in the names).
inline constexpr const char* kTrajectoryHeader =
    "t_s,phase,com_x_m,com_y_m,com_z_m,com_vx_mps,com_vy_mps,com_ax_mps2,com_ay_mps2,zmp_x_m,zmp_y_m";

/// gaitkit.plan/1: per segment t_start, duration, phase, step, height, omega, ZMP
/// polynomial coefficients, V, W and the COG state at its start per axis, and the
/// terminal COG state. `footsteps` (may be null) is embedded for downstream tools, over
/// the blocks its document carries (`footsteps_extra`, FootstepsDocument::extra).
io::Json plan_to_json(const Plan& plan, const Footsteps* footsteps, const io::Json& footsteps_extra = io::Json::object());

/// Reads a gaitkit.plan/1 document back into a Plan (validated; InputError on problems).
Plan plan_from_document(const io::Document& doc);

/// A source of trajectory samples, called until it returns false.
using SampleSource = std::function<bool(PlanState&)>;

/// Streams samples to `out` as CSV rows (header kTrajectoryHeader); times on the grid
/// k dt are written at dt's precision (io::TimeGrid).
void write_trajectory_csv(const SampleSource& next, double dt, io::OutputFile& out);

/// The analytic trajectory of `plan` at period dt (Sampler), streamed to `out`. The caller
/// checks dt first (check_sampling_period): the Sampler ends off the grid otherwise.
void write_trajectory_csv(const Plan& plan, double dt, io::OutputFile& out);

}  // namespace gaitkit::plan
