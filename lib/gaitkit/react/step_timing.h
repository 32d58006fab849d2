#pragma once
// Step-timing adaptation (the `timing` strategy; Khadiv et al. 2016, "Step timing
// adjustment: a step toward generating robust gaits", in the DCM form): besides the foot
// placement, the remaining single-support time tau of the current step is a decision
// variable within bounds.
//
// The foot placement's answer to a push is linear in the capture point's offset at
// landing, and that offset grows as e^{w tau} while the stance foot carries the robot
// (capture/capture_point.h): landing sooner shrinks the step change the push needs by
// e^{w (tau - tau_c)} against the current plan's tau_c. With c the QP cost (19) of the
// step change at tau_c (sum of Q |delta|^2 over the free steps), the choice minimises
//   J(tau) = c e^{2 w (tau - tau_c)} + weight (tau - tau_0)^2,
// tau_0 the walk's own remaining time: convex in tau, so a bounded 1-D search (bisection on
// J' = 0) finds it; then the nearest control tick. Bounds: the step's whole single support
// within [min_single_support, max_single_support], and at least one period left.
// The swing foot lock is a lock on the position only: inside it the foot may still land
// sooner (at the place the walk has it).
#include "gaitkit/plan/footsteps.h"

namespace gaitkit::react {

struct TimingLimits {
  double min_single_support = 0.4;  ///< s: the shortest single support (the swing's minimum time)
  double max_single_support = 1.0;  ///< s: the longest
  double weight = 1.0;              ///< m^2/s^2: cost of a timing change in the units of the QP cost (Q = 1/m^2)
};

struct TimingChoice {
  double remaining = 0;  ///< s: the chosen remaining single-support time
  double duration = 0;   ///< s: the whole single support it makes (a whole number of periods)
  bool changed = false;  ///< not the current plan's
};

/// What the timing strategy did to the current step at a reactive step (gait-react's
/// "timing" block of the reaction).
struct TimingChange {
  int step = -1;                      ///< the stance step whose single support it is
  double remaining_before = 0;        ///< s: the remaining single support of the current plan
  double remaining = 0;               ///< s: the chosen one
  double single_support_before = 0;   ///< s: the whole single support of the current plan
  double single_support = 0;          ///< s: the chosen one
  bool changed = false;
};

/// The remaining single-support time for a step change of cost `cost` at the current
/// remaining time tau_c, `elapsed` s into the single support, tau_0 the walk's own remaining
/// time, control period dt (see above).
TimingChoice choose_remaining_time(double cost, double omega, double elapsed, double tau_c, double tau_0, double dt,
                                   const TimingLimits& limits);

/// The walk with the single support on `step` lasting `duration` s.
plan::Footsteps with_single_support(const plan::Footsteps& walk, int step, double duration);

}  // namespace gaitkit::react
