#pragma once
// The analytic plan: a piecewise "exponential plus polynomial" COG per axis, the exact
// solution of the LIPM x'' = omega_j^2 (x - p) on every segment (13).
//
// Plan once, query many times: a Plan is a value; at() evaluates the closed form at any
// t, Sampler walks it at a fixed rate in O(1) per sample.
//
// Single/double starts propagate the COG from start.com through the segments, (14).
// Rest starts solve the boundary-value problem of reference [9] (Morisawa 2007): the
// first and last segments carry ZMP p_nom(tau) + c tau^2 (T - tau)^2 whose free
// coefficients c make the COG start at the given state and end at rest. It is solved
// in the exponential basis of lipm::AxisSegment as one sparse, well-conditioned linear
// system over all segments (continuity of x and xdot at every bound), shared by x and y.
#include <array>
#include <vector>

#include "gaitkit/lipm/segment.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/layout.h"

namespace gaitkit::plan {

struct Segment {
  SegmentSpec spec;
  double t_start = 0;
  std::array<lipm::AxisSegment, 2> axis;  ///< x, y
  double t_end() const { return t_start + spec.duration; }
};

/// Per-axis COG/ZMP state at one instant, with the COG height and the segment.
struct PlanState {
  double t = 0;
  std::size_t segment = 0;
  Phase phase = Phase::SS;
  std::array<lipm::AxisState, 2> axis;
  double com_z = 0;
};

class Plan {
 public:
  Plan() = default;
  Plan(std::vector<Segment> segments, double gravity, StartPhase start);

  const std::vector<Segment>& segments() const { return segments_; }
  double gravity() const { return gravity_; }
  StartPhase start_phase() const { return start_; }
  double t_begin() const { return segments_.front().t_start; }
  double t_end() const { return segments_.back().t_end(); }
  /// Index of the segment containing t (a boundary belongs to the segment starting there).
  std::size_t segment_at(double t) const;
  PlanState at(double t) const;  ///< closed form (13)
  PlanState terminal() const { return at(t_end()); }

 private:
  std::vector<Segment> segments_;
  double gravity_ = 9.81;
  StartPhase start_ = StartPhase::Rest;
};

/// COG state [x, xdot] per axis.
using ComState = std::array<Eigen::Vector2d, 2>;

/// Propagates the COG from `x0` at t0 through the segments, (13)-(14).
Plan propagate(const std::vector<SegmentSpec>& specs, double t0, const ComState& x0, double gravity,
               StartPhase start);

/// Boundary-value problem of reference [9]: the free quartic coefficient of the first
/// and of the last segment bring the COG from `x0` at t0 to rest over `x_final`
/// (per axis). Throws NumericalError if the system is singular.
Plan solve_rest_to_rest(std::vector<SegmentSpec> specs, double t0, const ComState& x0,
                        const Eigen::Vector2d& x_final, double gravity, StartPhase start);

/// The analytic plan of a footstep document (propagation or BVP by start phase).
Plan plan_analytic(const Footsteps& f);

/// The COG state a single/double plan starts from: start.com, or at rest over the first
/// ZMP point.
ComState initial_com(const Footsteps& f, const std::vector<SegmentSpec>& specs);

}  // namespace gaitkit::plan
