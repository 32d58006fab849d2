#pragma once
// Early stop of a closed-loop run: the run ends as soon as its outcome is decided.
//
// A fall decides itself (the judge stops at it). The other way a run can be decided is
// "back on the plan": the push is over and what is left of the disturbance provably
// changes nothing any more. The rule:
//
//   After the push has ended (zero force from the next tick on), with ideal sensors (no
//   noise, bias or delay), a walk of one omega (constant COG height) and the linear
//   feedback law (strategy combined, feedback or step; not the limit poles), the deviation
//   from the current plan per axis, s = (x_dis, xdot_dis, pd, p_F) (COG position and
//   velocity minus the plan's, the feedback ZMP offset pd = p_cmd - p_ideal, the ZMP
//   equivalent of the filtered force estimate), obeys as long as the ZMP command is not
//   saturated and no re-plan happens the exact linear recursion of DeviationModel:
//     u = k1 x_dis + k2 xdot_dis + k3 (pd + p_F)
//     (x_dis, xdot_dis) <- the LIPM over dt under the ZMP deviation pd + u tau (held: pd)
//     pd <- pd + u dt,  p_F <- e^{-g_LPF dt} p_F
//   (the plan is an exact LIPM solution of its own ZMP; the plant, the estimator (24)-(27)
//   without a push and the feedback are linear in the deviation). decided() iterates this
//   recursion over every remaining tick of the run (to the end of the plan + settle, a
//   finite horizon, no extrapolation) and checks, at every predicted tick, every decision
//   the full run would take there, each with a margin of kSlack:
//     - the ZMP command p_ideal + pd inside the plant's support polygon (no saturation,
//       so the recursion stays valid);
//     - the selector e = (x_dis - p_F) + xdot_dis/w strictly inside its bounds whenever a
//       stepping strategy could re-plan (alpha = 0: no re-plan, the walk stays as it is);
//     - |x_dis| below the fall distance; after the last landing, the capture point
//       x + xdot/w inside the support polygon (no fall);
//     - |pd| (= |p - p_ideal|, the ZMP deviation the run reports) below the peak already
//       recorded, |x_dis| below the recorded COG peak (the peaks cannot change);
//     - after the last tick, |v| < 0.05 m/s and x over the final support polygon
//       (recovered).
//   By induction over the ticks, the full run then takes the same decisions as the
//   prediction: no saturation, no re-plan, no fall, peaks unchanged, recovered. So the
//   outcome (recovered, fall time, modified steps, replans) and the peaks of the run are
//   known and equal to those of the full-length run. When any check fails the run goes
//   on (and is checked again later).
//
// Exactness: the recursion is exact in real arithmetic. In floating point the run and the
// prediction differ by rounding (the deviations are differences of O(1 m) quantities and
// the loop is exponentially stable, so the rounding does not accumulate; measured below
// 1e-10 m, test_early_stop), a ten-thousandth of kSlack = 1e-6 (m, m/s), the margin every
// comparison keeps. The tiny force estimate rounding leaves without a push (~1e-14 N,
// 1e-17 m of p_F) is covered by the same margin.
#include <array>
#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "gaitkit/control/feedback.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/plan/sampler.h"
#include "gaitkit/robot/robot.h"
#include "gaitkit/sim/support.h"

namespace gaitkit::sim {

struct SimConfig;

inline constexpr double kEarlyStopSlack = 1e-6;  ///< m (and m/s): margin of every prediction

/// The deviation from the plan of one axis at the start of a tick.
struct Deviation {
  double x = 0, v = 0, pd = 0, pf = 0;
};

/// The closed loop in deviation form (above), one axis (x and y alike).
class DeviationModel {
 public:
  DeviationModel() = default;
  /// `lpf_gain`: the gain 1 - e^{-g_LPF dt} of the estimator's filter (25).
  DeviationModel(double omega, double dt, const control::FeedbackGains& k, double lpf_gain);
  /// One tick: the feedback input and the LIPM over dt under the ZMP deviation pd + u tau.
  void step(Deviation& s) const;
  /// One tick after the end of the plan: the ZMP command p_T + pd held over the period,
  /// about the plan's terminal state (x_T, v_T) and ZMP p_T (exact even if the terminal
  /// state were not an equilibrium).
  void step_held(Deviation& s, double x_T, double v_T, double p_T) const;
  double omega() const { return w_; }

 private:
  double w_ = 0, dt_ = 0, ch_ = 1, sh_ = 0, mu_ = 1;
  control::FeedbackGains k_;
};

/// What every remaining tick of a plan allows, per tick t_k = k dt, k = first..n_ticks-1:
/// lower bounds of the distances the decisions keep (a distance inside a convex polygon is
/// the smallest distance to the lines of its edges). Either `stored` for every tick at
/// construction (the sweep shares the margins of its walk between all cells, read-only),
/// or streamed: computed as a prediction walks forward (at() with k increasing from
/// first(); a check that fails early costs little; not thread-safe). Walk, plan and robot
/// are referred to, not copied: they must stay as they are while the margins are used.
class DecisionMargins {
 public:
  DecisionMargins(const plan::Footsteps& walk, const plan::Plan& plan, const robot::Robot& robot, double dt,
                  std::size_t n_ticks, std::size_t first, bool stored);
  DecisionMargins(const DecisionMargins&) = delete;
  DecisionMargins& operator=(const DecisionMargins&) = delete;
  struct Tick {
    double saturation;                    ///< depth of p_ideal in the plant's support polygon
    std::array<double, 2> lower, upper;   ///< selector bounds (lower <= 0 <= upper) per axis
    bool can_replan;                      ///< before the end of the plan and not in a rest phase
    double capture;                       ///< depth of the ideal capture point (inf: not judged)
  };
  std::size_t first() const { return first_; }
  std::size_t n_ticks() const { return n_ticks_; }
  bool stored() const { return stored_; }
  const Tick& at(std::size_t k) const { return stored_ ? ticks_[k - first_] : stream(k); }
  double t_end() const { return plan_.t_end(); }
  std::array<double, 2> x_T{}, v_T{}, p_T{};  ///< the plan's terminal state and ZMP
  double final_polygon = 0;  ///< depth of x_T in the final support polygon
  double dt = 0;

 private:
  struct Region {  ///< a support polygon as half-planes n.p <= c, and its bounding box
    std::vector<Eigen::Vector2d> normal;
    std::vector<double> offset;
    Eigen::Vector2d lo, hi;
    double depth(const Eigen::Vector2d& p) const;
  };
  const Tick& stream(std::size_t k) const;
  Tick compute(std::size_t k, const plan::PlanState& ideal) const;
  const Region& region(std::size_t segment) const;
  static Region region_of(const Polygon& poly);
  const plan::Footsteps& walk_;
  const plan::Plan& plan_;
  const robot::Robot& robot_;
  std::size_t first_ = 0, n_ticks_ = 0;
  bool stored_ = false;
  double last_landing_ = 0;
  mutable std::vector<std::optional<Region>> regions_;
  std::vector<Tick> ticks_;  ///< stored
  // streamed: the plan sampled tick by tick, the last tick computed
  mutable std::optional<plan::Sampler> sampler_;
  mutable std::size_t sampled_ = 0;
  mutable plan::PlanState ideal_;
  mutable Tick current_{};
};

/// Whether the rule can apply at all to runs of this walk and configuration (ideal
/// sensors, one omega, the linear feedback law, a walk starting at t = 0).
bool early_stop_applies(const plan::Plan& plan, const SimConfig& cfg);

/// What the run knows at the start of tick `tick` (after the push): per axis the
/// deviation, the peaks so far, and the limits the judge applies.
struct RunSnapshot {
  std::size_t tick = 0;
  std::array<Deviation, 2> dev;
  double peak_zmp_dev2 = 0;  ///< squared
  double peak_cog = 0;
  double fall_distance = 0;
  bool stepping = false;  ///< a stepping strategy (combined, step)
};

/// True when, by the rule above, the rest of the run (ticks `tick`..n_ticks-1) changes
/// neither the outcome nor the peaks and the run ends recovered.
bool decided_recovered(const DeviationModel& model, const DecisionMargins& margins, const RunSnapshot& now);

}  // namespace gaitkit::sim
