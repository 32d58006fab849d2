#pragma once
// Fixed-rate sampling of a Plan in O(1) per sample: t_k = t_begin + k dt (computed, not
// accumulated), k = 0..floor(T/dt), plus the final time when it is off the grid. A sample
// on a boundary belongs to the segment that starts there.
//
// The segments are walked in order; within a segment both exponentials of the basis
// e^{w(tau-T)}, e^{-w tau} (shared by x and y) advance by one multiplication each per
// sample and are re-seeded from exp() every kResync samples and at every segment start,
// so the result agrees with the closed form to ~1e-13 relative.
#include <cstddef>

#include "gaitkit/plan/plan.h"

namespace gaitkit::plan {

/// InputError unless dt samples the plan on a whole grid: dt > 0, not longer than the
/// plan, and dividing its duration (else the last interval would be shorter than dt, as
/// the Sampler's final off-grid sample is). The tools check this before sampling.
void check_sampling_period(const Plan& plan, double dt);

class Sampler {
 public:
  static constexpr int kResync = 512;
  /// Starts at sample `first` (k = first..): as if the samples before it had been drawn.
  Sampler(const Plan& plan, double dt, std::size_t first = 0);
  /// Total number of samples.
  std::size_t size() const { return count_; }
  /// Writes the next sample; false when done.
  bool next(PlanState& out);

 private:
  void enter(std::size_t seg, double tau);
  const Plan& plan_;
  double dt_, t0_;
  std::size_t count_ = 0, k_ = 0, seg_ = 0;
  bool final_off_grid_ = false;
  std::size_t grid_last_ = 0;
  // recurrence state of the current segment
  double eu_ = 0, es_ = 0, ru_ = 1, rs_ = 1, next_boundary_ = 0;
  double dz_rate_ = 0;  ///< COG height slope of the segment, m/s
  int since_sync_ = 0;
};

}  // namespace gaitkit::plan
