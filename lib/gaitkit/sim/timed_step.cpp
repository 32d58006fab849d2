#include "gaitkit/sim/timed_step.h"

#include <algorithm>

#include "gaitkit/io/error.h"
#include "gaitkit/react/replan.h"
#include "gaitkit/sim/contact.h"
#include "gaitkit/sim/reach.h"

namespace gaitkit::sim {

namespace {

// f() succeeded: the problems it solves (re-plan, window QP) may have no solution at the
// new timing, and then the timing is not changed.
template <class F>
bool attempt(F&& f) {
  try {
    f();
    return true;
  } catch (const InputError&) {
    return false;
  } catch (const NumericalError&) {
    return false;
  }
}

}  // namespace

std::vector<double> single_support_durations(const plan::Plan& plan, std::size_t n_steps) {
  std::vector<double> d(n_steps, 0.0);
  for (const auto& s : plan.segments())
    if (s.spec.phase == plan::Phase::SS && s.spec.step >= 0 && std::size_t(s.spec.step) < n_steps)
      d[std::size_t(s.spec.step)] = s.spec.duration;
  return d;
}

std::vector<int> locked_steps(const std::vector<double>& landing, double t, double lock) {
  std::vector<int> locked;
  for (std::size_t s = 0; s < landing.size(); ++s)
    if (landing[s] - t < lock) locked.push_back(int(s));
  return locked;
}

std::optional<TimedStep> adapt_step_timing(const plan::Footsteps& walk0, const plan::Plan& plan0, double t,
                                           const plan::PlanState& ideal_state, const std::array<Eigen::Vector2d, 2>& shift,
                                           const react::PushReactionOptions& reaction,
                                           const std::optional<react::PushReaction>& r, const StepTimingContext& ctx) {
  const std::size_t seg_index = ideal_state.segment;
  const plan::Segment& seg = plan0.segments()[seg_index];
  if (seg.spec.phase != plan::Phase::SS || seg_index + 1 >= plan0.segments().size()) return std::nullopt;
  const int stance = seg.spec.step;
  // the QP cost (19) of the step change at the current timing (Q = 1); no feasible step:
  // a cost that makes the soonest landing the choice
  double cost = 1e3;
  if (r) {
    cost = 0;
    for (int s : r->window_steps) cost += r->deltas[std::size_t(s)].squaredNorm();
  }
  // the single support began at the first of the plan's segments on this stance (a re-plan
  // splits the segment it happens in)
  std::size_t first = seg_index;
  while (first > 0 && plan0.segments()[first - 1].spec.phase == plan::Phase::SS &&
         plan0.segments()[first - 1].spec.step == stance)
    --first;
  const double elapsed = t - plan0.segments()[first].t_start, tau_c = seg.t_end() - t;
  const double own = stance >= 0 && std::size_t(stance) < ctx.single_support0.size() ? ctx.single_support0[std::size_t(stance)]
                                                                                      : elapsed + tau_c;
  const react::TimingChoice choice =
      react::choose_remaining_time(cost, seg.spec.omega, elapsed, tau_c, own - elapsed, ctx.dt, ctx.limits);
  TimedStep out;
  out.change = {stance, tau_c, choice.remaining, elapsed + tau_c, choice.duration, choice.changed};
  if (!choice.changed) return out;

  plan::ComState ideal;
  for (int a = 0; a < 2; ++a) ideal[a] = Eigen::Vector2d(ideal_state.axis[a].x, ideal_state.axis[a].v);
  plan::Footsteps walk = react::with_single_support(walk0, stance, choice.duration);
  plan::Plan plan;
  const auto plan_from_ideal = [&] { plan = react::splice(plan0, t, react::replan_from(walk, walk0, plan0, t, ideal)); };
  if (!attempt(plan_from_ideal)) return out;
  react::PushReactionOptions opt = reaction;
  opt.locked = locked_steps(landing_times(plan, walk.steps.size()), t, ctx.lock);
  react::PlacementOptions unbounded = reaction.placement;
  unbounded.max_deviation.reset();
  unbounded.use_document_bounds = false;
  unbounded.limits.reset();
  std::vector<int> steps;
  react::Placement before, after;
  if (!attempt([&] {
        before = react::place_footsteps(react::cut_window(walk0, plan0, t, ideal, ctx.window, &steps), unbounded);
        after = react::place_footsteps(react::cut_window(walk, plan, t, ideal, ctx.window, &steps), unbounded);
      }))
    return out;
  Eigen::Vector2d last = Eigen::Vector2d::Zero();
  for (int i : react::free_steps(after.result)) {
    const int s = steps[std::size_t(i)];
    if (std::find(opt.locked.begin(), opt.locked.end(), s) != opt.locked.end()) continue;
    last = after.result.steps[std::size_t(i)].position.head<2>() - before.result.steps[std::size_t(i)].position.head<2>();
    walk.steps[std::size_t(s)].position.head<2>() += last;
  }
  for (std::size_t s = std::size_t(steps.back()) + 1; s < walk.steps.size(); ++s) walk.steps[s].position.head<2>() += last;
  if (!attempt(plan_from_ideal)) return out;
  out.step = reactive_step_within_reach(walk, plan, t, shift, opt);
  if (out.step) out.step->timing = out.change;
  return out;
}

react::PushReaction react_to_push_timed(const plan::Footsteps& walk, const plan::Plan& plan, double t,
                                        const react::EstimatedPush& push, const react::PushReactionOptions& opt,
                                        const StepTimingContext& ctx) {
  react::PushReaction r = react_to_push_within_reach(walk, plan, t, push, opt);
  std::array<Eigen::Vector2d, 2> shift;
  for (int a = 0; a < 2; ++a) shift[a] = r.selection[a].alpha * push.disturbance[a];
  if (!r.stepped) return r;  // all feedback: no step whose timing could change
  std::optional<TimedStep> timed = adapt_step_timing(walk, plan, t, plan.at(t), shift, opt, r, ctx);
  if (!timed) return r;  // not in single support
  if (timed->step) {
    timed->step->p_dis = r.p_dis;
    timed->step->selection = r.selection;
    return std::move(*timed->step);
  }
  react::TimingChange kept = timed->change;
  kept.remaining = kept.remaining_before;
  kept.single_support = kept.single_support_before;
  kept.changed = false;
  r.timing = kept;
  return r;
}

}  // namespace gaitkit::sim
