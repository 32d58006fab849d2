#pragma once
// The feedback poles as the fits parameterise them (residuals.h): theta <-> poles, the
// gains of the poles at a control period, and the start sets of the pole slots.
#include <array>
#include <complex>
#include <optional>
#include <vector>

#include "gaitkit/fit/residuals.h"
#include "gaitkit/fit/result.h"

namespace gaitkit::fit {

/// Physical poles of theta (sorted by real part, then imaginary part).
std::vector<Pole> poles_from_theta(const double* theta, PoleShape shape);
/// theta of poles (real triple or one conjugate pair + a real pole, all negative real
/// parts, which sets `shape`); nullopt for any other set.
std::optional<std::array<double, 3>> theta_from_poles(const std::vector<std::complex<double>>& p, PoleShape& shape);

/// Poles -> gains of a controller running at period dt (see residuals.h).
GainModel make_gain_model(double omega, double dt, bool sampled);

/// A start of the three pole slots.
struct PoleStart {
  std::array<double, 3> theta{};
  PoleShape shape = PoleShape::Real;
};
/// Starts: the guess (when not empty) and four fixed sets about omega, each in its own
/// shape and in the other shape near the same poles; only `shape` when given.
std::vector<PoleStart> pole_starts(const std::vector<std::complex<double>>& guess, double omega,
                                   std::optional<PoleShape> shape);

}  // namespace gaitkit::fit
