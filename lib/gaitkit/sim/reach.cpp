#include "gaitkit/sim/reach.h"

#include "gaitkit/io/error.h"

namespace gaitkit::sim {

namespace {

using Shift = std::array<Eigen::Vector2d, 2>;

Shift scaled(const Shift& s, double k) { return {s[0] * k, s[1] * k}; }

// f() or, when the problem it solves has no solution (NumericalError: singular, infeasible
// bounds; InputError: no window can be cut at t), nothing. The one place where the
// reactive step's failures become an empty result.
template <class F>
auto attempt(F&& f) -> std::optional<decltype(f())> {
  try {
    return f();
  } catch (const NumericalError&) {
    return std::nullopt;
  } catch (const InputError&) {
    return std::nullopt;
  }
}

}  // namespace

std::optional<react::PushReaction> reactive_step_within_reach(const plan::Footsteps& walk, const plan::Plan& plan,
                                                              double t, const Shift& shift,
                                                              const react::PushReactionOptions& opt) {
  auto footsteps = [&](double scale) {
    return attempt([&] { return react::reactive_walk(walk, plan, t, scaled(shift, scale), opt); });
  };
  double scale = 1.0;
  std::optional<react::PushReaction> r = footsteps(scale);
  if (!r) {
    double lo = 0, hi = 1;  // lo feasible (no step), hi not
    for (int it = 0; it < 8; ++it) {
      const double mid = 0.5 * (lo + hi);
      (footsteps(mid) ? lo : hi) = mid;
    }
    if (!(lo > 0)) return std::nullopt;
    scale = lo;
    r = footsteps(scale);
    if (!r) return std::nullopt;
  }
  r->t = t;
  r->share = scale;
  const bool planned = attempt([&] {
                         react::replan_trajectory(*r, walk, plan, scaled(shift, scale));
                         return true;
                       }).has_value();
  if (!planned) return std::nullopt;
  return r;
}

}  // namespace gaitkit::sim
