#pragma once
// The capturability envelope of a push: the smallest number of steps N <= N_max with which
// the LIPM can still be brought to rest after the push, under the limits the controller has
// (schedule.h: the walk's timing, the lock, the reach, the soles), whatever the controller
// (Koolen et al. 2012, "Capturability-based analysis and control of legged locomotion,
// Part 1": N-step capturability, with the finite foot).
//
// Model (per axis; the supports and reaches are boxes, schedule.h, so x and y decouple and
// share only the number of steps): from t0 (the push's first tick, state = the walk's, as
// the undisturbed closed loop has it) the ZMP p(t) may be anywhere in the support of the feet
// on the ground, during the push as after it; feet land at the walk's times where the reach
// lets them. "Captured with k steps": after the k-th landing after t0 (k = 0: none) the robot
// stops stepping, keeps the feet it has on the ground (a double support once a step has
// landed), and the capture point lies in that support at tau_k = max(landing_k, end of the
// push): then p = xi holds it there for ever (x converges to it). Conversely every motion
// that comes to rest with k landings is captured this way: a capture point outside a fixed
// support only runs away (capture_point.h), so it must be inside at tau_k.
//
// Closed form. Over the phases j = 0..P of constant support [lo_j, hi_j] from T_0 = t0 to
// the k-th landing T_P (the support from there on is kept: phase P), any ZMP history acts
// like a constant ZMP in each phase (capture_point.h), and
//   xi(tau) e^{-w (tau - t0)} = xi0 + shift - sum_{j<P} (e^{-w (T_j - t0)} - e^{-w (T_{j+1} - t0)}) p_j
//                               - (e^{-w (T_P - t0)} - e^{-w (tau - t0)}) p_P,
// so the capture condition lo_P <= xi(tau) <= hi_P with p_j in [lo_j, hi_j] reads
//   sum_j W_j lo_j  <=  xi0 + shift  <=  sum_j W_j hi_j,
//   W_j = e^{-w (T_j - t0)} - e^{-w (T_{j+1} - t0)} (j < P),  W_P = e^{-w (T_P - t0)}
// (the W sum to 1: a time-discounted average of the supports; tau drops out). The push
// enters only through its shift (the bang-bang ZMP at the far edge during the push is the
// p_j = hi_j of the phases it covers). The bounds are increasing in the foot positions (a
// double support's box is [min of the feet's lo, max of their hi]), so over the reach the
// largest upper bound is at the feet's farthest corner and the smallest lower bound at the
// nearest; one foot placement meets both (the bounds are continuous on the segment between
// the corners, and lower <= upper there), so the region of xi0 capturable with k steps is,
// per axis,
//   [sum_j W_j lo_j(c_min) - shift, sum_j W_j hi_j(c_max) - shift].
// With max_step the reach is a chain of difference constraints; c_min, c_max are its least
// and greatest elements (a lattice), and the argument is the same.
//
// Step timing (CaptureLimits::single_support): the T_j then depend on the single supports'
// durations d. The ranges of d are cut into cells of at most 20 ms (coarser when there are so
// many durations that the cells would exceed 8,000: 30 ms for 3 steps); at each cell's centre the
// bounds above are evaluated and widened by what the cell can add: written as
// sum_j W_j h_j = h_0 + sum_{j>=1} e^{-w (T_j - t0)} (h_j - h_{j-1}), each e^{-w (T_j - t0)} moves
// by at most e^{-w (T_j - t0)} (e^{w s_j} - 1) when T_j moves by s_j (half the cells of the
// durations before it). The region is the box of the smallest widened lower and the largest
// widened upper bound over the cells: a superset of the capturable capture points (the
// axes share d, the box does not insist on it), so still an upper bound for every controller.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "gaitkit/capture/capture_point.h"
#include "gaitkit/capture/schedule.h"
#include "gaitkit/sim/push_profile.h"

namespace gaitkit::capture {

/// The capture points at t0 from which the push can be captured with exactly `steps` landings.
struct CaptureRegion {
  int steps = 0;
  double t_capture = 0;          ///< tau_k, s
  std::array<Interval, 2> xi0{};  ///< per axis; empty (lo > hi) when the reach admits no such steps
  /// Signed distance inside (> 0) or outside (< 0) of the box, m (the smaller over the axes).
  double margin(const Eigen::Vector2d& xi) const;
  bool contains(const Eigen::Vector2d& xi) const { return margin(xi) >= 0; }
};

struct CaptureEnvelope {
  std::vector<CaptureRegion> regions;  ///< steps = 0, 1, ... up to N_max or the landings left
  /// The smallest number of steps whose region contains xi0 (the walk's capture point at t0); empty: none.
  std::optional<int> capturable_steps(const Eigen::Vector2d& xi0) const;
};

/// The regions of the schedule for a push of `load` (load.t_begin = schedule.t0).
CaptureEnvelope capture_envelope(const CaptureSchedule& schedule, const PushLoad& load, const CaptureLimits& limits);

/// The capturability of `push` on the walk (a rest walk, `plan` its analytic plan) as the
/// LIPM plant applies it at control period dt: the smallest N <= limits.max_steps, empty
/// when not capturable within it.
std::optional<int> push_capturability(const plan::Footsteps& walk, const plan::Plan& plan, const robot::Robot& robot,
                                      const sim::SimPush& push, double dt, const CaptureLimits& limits);

}  // namespace gaitkit::capture
