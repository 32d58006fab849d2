#pragma once
// The segment transition of Sec. IV-B: X(T_{j+1}) = A X(T_j) + B1 p(T_j) + B2 p(T_{j+1})
// for the cubic ZMP (11) with boundary values p = [p, pdot]^T.
#include <Eigen/Core>

namespace gaitkit::lipm {

struct Transition {
  Eigen::Matrix2d A, B1, B2;
};

/// A, B1, B2 with ERRATA E5 (five entries of the printed B1, B2 are wrong).
Transition transition(double omega, double duration);

/// The matrices exactly as printed in the paper (for the printed-vs-corrected tests only).
Transition transition_as_printed(double omega, double duration);

}  // namespace gaitkit::lipm
