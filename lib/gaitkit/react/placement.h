#pragma once
// Reactive foot placement (Sec. IV-D..F) on a footstep document whose start phase is
// single or double: the steps after the fixed ones (ERRATA E6) are moved, per axis, so
// that the COG reaches the terminal condition, minimising (20).
//
// With the boundaries of layout() and (14): X(T_{m+1}) = Ahat X(T_1) + Bhat P, where each
// ZMP bound is either fixed (the stance foot(s), start.zmp) or owned by a free foot k:
// p = x_f(k) + (R_k x_ini|end)_axis, pdot = 0 (15)-(17), i.e. P = K x_f + P_offset (18).
// The terminal condition is folded into the constraint (ERRATA E7):
//   M = Bhat_free K - E,  N = Xc - Ahat X(T_1) - Bhat_fixed P_fixed - Bhat_free P_offset,
// E picking the last free foot, Xc = [0, 0] (COG over the last foot: the paper) or
// [(R x_end)_axis, 0] (over the last ZMP point). Both rows are then scaled by L, the
// unstable / stable split of ERRATA E9 with the same solution and cond ~ 1: for one omega
// L = [[e^{-S}, e^{-S}/w], [1, -1/w]] (S = sum omega_j T_j) up to row scaling; in general
// (com_z varying along the window) L = [u1^T / sigma1; u2^T] from the SVD of Ahat.
#include <array>
#include <optional>
#include <vector>

#include "gaitkit/lipm/chain.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/layout.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/react/qp.h"
#include "gaitkit/react/step_limits.h"

namespace gaitkit::react {

enum class Terminal { Foot, Zmp };
const char* to_string(Terminal t);

struct PlacementOptions {
  Terminal terminal = Terminal::Foot;
  std::vector<double> weights;        ///< diagonal of Q, one per free step (empty: walk.qp_weights or 1)
  std::array<bool, 2> axes{true, true};  ///< which of x, y are re-planned (z never changes)
  std::optional<double> max_deviation;   ///< |x_f - x_ref| <= d on every free step and axis
  bool use_document_bounds = true;       ///< per-step "bounds" of the document
  /// Kinematic step limits (step_limits.h) on the moved steps: rows of the QP coupling x
  /// and y (in the frame of the step before). Solved per axis first: when that solution
  /// meets every row it is the answer (bit for bit the unconstrained one); otherwise one
  /// QP over both axes (solve_qp). Rows whose steps are all fixed or pinned are left out.
  std::optional<StepLimits> limits;
  /// Per document step: the limits apply to position + offset (the walk the document's
  /// placement is added to; empty: zero).
  std::vector<Eigen::Vector2d> offsets;
};

/// The InputError of PlacementOptions::weights that do not fit the free steps (count, or a
/// weight that is not a positive number): a tool reports it under its flag (io::for_flag).
class WeightsError : public InputError {
 public:
  using InputError::InputError;
};

struct AxisPlacement {
  QpProblem problem;  ///< scaled (ERRATA E9) problem that was solved
  Eigen::Matrix2d scaling = Eigen::Matrix2d::Identity();  ///< L of ERRATA E9 (problem.M = L M)
  QpSolution solution;
  Eigen::Vector2d terminal_residual = Eigen::Vector2d::Zero();  ///< X(T_{m+1}) - target, via (14)
  bool bounded = false;
};

/// The step-limit rows of a placement and what the solution does with them.
struct StepConstraints {
  std::vector<StepRow> rows;       ///< document step indices
  std::vector<Active> active;      ///< per row, at the solution
  std::vector<double> multiplier;  ///< per row (>= 0 on the active side)
  bool coupled = false;            ///< the per-axis solution broke a row: solved over both axes
};

struct Placement {
  std::vector<int> free_steps;                   ///< indices into footsteps.steps
  std::array<std::optional<AxisPlacement>, 2> axis;
  StepConstraints constraints;                   ///< with PlacementOptions::limits
  Terminal terminal = Terminal::Foot;
  plan::Footsteps result;  ///< the document with the free steps moved
};

/// The indices of the free steps of a single/double document (ERRATA E6).
std::vector<int> free_steps(const plan::Footsteps& f);

/// Builds and solves the QP per axis. InputError for a rest document or wrong qp_weights,
/// WeightsError for wrong opt.weights (count, non-positive); NumericalError for fewer than two free steps, a
/// singular system or infeasible bounds.
Placement place_footsteps(const plan::Footsteps& f, const PlacementOptions& opt);

/// place_footsteps for a re-planning loop: the workspace (layout, chain (14)) and the
/// output are reused, so that a re-plan of the same shape as the previous one performs no
/// heap allocation (unbounded QP; the bounded solver still allocates).
class Replanner {
 public:
  /// Same contract and result as place_footsteps(f, opt), written into `out`.
  void place(const plan::Footsteps& f, const PlacementOptions& opt, Placement& out);

 private:
  std::vector<plan::SegmentSpec> segs_;
  std::vector<lipm::SegmentTiming> timing_;
  lipm::ChainCache chain_cache_;  ///< transitions of the previous re-plan (most segments recur)
  lipm::Chain chain_;
  std::vector<int> owner_, column_;
  std::vector<double> weights_;
  QpProblem joint_;  ///< both axes, with the step-limit rows
  QpWorkspace qp_workspace_;
  QpSolution joint_solution_;
  /// out.constraints from opt.limits (cleared without them), and the two-axis QP when the
  /// per-axis solution breaks a row.
  void constrain(const plan::Footsteps& f, const PlacementOptions& opt, Placement& out);
};

/// The "reaction" block: free indices, reference and new positions, deltas, Lagrange
/// multipliers, active bounds, terminal residual.
io::Json placement_to_json(const Placement& p, const plan::Footsteps& reference);

}  // namespace gaitkit::react
