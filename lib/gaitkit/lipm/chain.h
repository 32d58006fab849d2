#pragma once
// Boundary-condition propagation (14): chaining the transitions of m cubic segments,
//   X(T_{m+1}) = Ahat X(T_1) + Bhat P,   P = [p(T_1), pdot(T_1), ..., p(T_{m+1}), pdot(T_{m+1})]^T,
//   Ahat = A^(m) ... A^(1),   block j of Bhat = (A^(m) ... A^(j+1)) (A^(j) B2^(j-1) + B1^(j)) ...
// The A^(j) do not commute when omega changes between segments (ERRATA E3): the products
// are accumulated from the last segment backwards, in order.
#include <Eigen/Core>

#include "gaitkit/lipm/transition.h"
#include <vector>

namespace gaitkit::lipm {

struct SegmentTiming {
  double omega = 0, duration = 0;
};

struct Chain {
  Eigen::Matrix2d A_hat;  ///< 2 x 2
  Eigen::MatrixXd B_hat;  ///< 2 x 2(m+1): columns (p, pdot) of each boundary T_1..T_{m+1}
};

/// (14) with the transitions of ERRATA E5.
Chain chain(const std::vector<SegmentTiming>& segments);
/// The transitions of the last chain_into call, reused for the segments whose omega and
/// duration are bit-identical (a re-planning loop: only the current segment's remaining
/// time changes between two re-plans).
struct ChainCache {
  std::vector<SegmentTiming> timing;
  std::vector<Transition> transition;
};

/// The same into `out` (B_hat's storage is reused when the size is unchanged); with a
/// cache, transitions of unchanged segments are not recomputed.
void chain_into(const std::vector<SegmentTiming>& segments, Chain& out, ChainCache* cache = nullptr);

}  // namespace gaitkit::lipm
