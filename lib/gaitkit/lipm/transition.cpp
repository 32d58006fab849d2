#include "gaitkit/lipm/transition.h"

#include <cmath>

namespace gaitkit::lipm {

// Sec. IV-B, ERRATA E5.
Transition transition(double w, double T) {
  const double wT = w * T, wT2 = wT * wT, wT3 = wT2 * wT;
  // cosh and sinh from one expm1 (accurate for small wT too): with em = e^{wT} - 1,
  // sinh = em (e^{wT} + 1) / (2 e^{wT}), cosh - 1 = em^2 / (2 e^{wT}).
  const double em = std::expm1(wT), e = 1 + em;
  const double s = 0.5 * em * (e + 1) / e, c = 1 + 0.5 * em * em / e;
  Transition t;
  t.A << c, s / w, w * s, c;
  t.B1 << ((6 - wT2) * c + 6) / wT2 - 12 * s / wT3, 2 * (2 * c + 1) / (w * wT) - (6 + wT2) * s / (w * wT2),
      w * (6 - wT2) * s / wT2 - 12 * w * (c - 1) / wT3, 4 * s / wT - ((6 + wT2) * c - 6) / wT2;
  t.B2 << (wT2 - 6 * c - 6) / wT2 + 12 * s / wT3, (2 * c + 4) / (w * wT) - 6 * s / (w * wT2),
      -6 * w * s / wT2 + 12 * w * (c - 1) / wT3, 1 + 2 * s / wT - 6 * (c - 1) / wT2;
  return t;
}

// Sec. IV-B as printed (wrong: see ERRATA E5). Kept to demonstrate the erratum in tests.
Transition transition_as_printed(double w, double T) {
  const double wT = w * T, wT2 = wT * wT, wT3 = wT2 * wT;
  const double c = std::cosh(wT), s = std::sinh(wT);
  Transition t;
  t.A << c, s / w, w * s, c;
  t.B1 << ((6 - wT2) * c + 6) / wT2 - 12 * s / wT3, 2 * (2 * c + 1) / (w * wT) - (6 + wT2) * s / (w * wT2),
      w * (6 - wT2) * s / wT2 - 12 * w * c / wT3, 4 * s / wT - (6 + wT2) * c / wT2;
  t.B2 << (-6 * c - 6 + wT2) / wT2 + 12 * s / wT3, (2 * c + 4) / (w * wT) - 6 / (w * wT2),
      -6 * w * s / wT2 + 12 * w * c / wT3, 2 * s / wT - 6 * c / wT2;
  return t;
}

}  // namespace gaitkit::lipm
