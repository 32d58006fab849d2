#include "gaitkit/sim/reach.h"

#include "gaitkit/io/error.h"

namespace gaitkit::sim {

namespace {

using Shift = std::array<Eigen::Vector2d, 2>;

Shift scaled(const Shift& s, double k) { return {s[0] * k, s[1] * k}; }

// f() or, when the problem it solves has no solution (NumericalError: singular, infeasible
// bounds or step limits; InputError: no window can be cut at t), nothing. The one place where the
// reactive step's failures become an empty result.
template <class F>
auto attempt(F&& f) -> std::optional<decltype(f())> {
  try {
    return f();
  } catch (const react::WeightsError&) {
    throw;  // the caller's weights do not fit the window: a usage error, not a missing solution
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

react::PushReaction react_to_push_within_reach(const plan::Footsteps& walk, const plan::Plan& plan, double t,
                                               const react::EstimatedPush& push, const react::PushReactionOptions& opt) {
  react::check_walking_at(plan, t);
  const react::PushSelection s = react::select_push(plan, t, push, opt);
  const bool moves = s.shift[0].norm() != 0 || s.shift[1].norm() != 0;
  std::optional<react::PushReaction> r;
  if (moves) r = reactive_step_within_reach(walk, plan, t, s.shift, opt);
  if (!r) {  // all to the feedback: the walk as it is
    r.emplace();
    r->t = t;
    r->walk = walk;
    r->trajectory = plan;
    r->deltas.assign(walk.steps.size(), Eigen::Vector2d::Zero());
    r->share = moves ? 0.0 : 1.0;
  }
  r->p_dis = s.p_dis;
  r->selection = s.selection;
  return *r;
}

}  // namespace gaitkit::sim
