#include "gaitkit/capture/schedule.h"

#include <algorithm>
#include <cmath>

#include "gaitkit/io/error.h"
#include "gaitkit/sim/contact.h"

namespace gaitkit::capture {

CaptureSchedule capture_schedule(const plan::Footsteps& walk, const plan::Plan& plan, const robot::Robot& robot,
                                 double t0, const CaptureLimits& limits) {
  const auto& segs = plan.segments();
  if (!(t0 >= plan.t_begin() && t0 < plan.t_end()))
    throw InputError("capturability: t = " + std::to_string(t0) + " s is outside the walk");
  CaptureSchedule s;
  s.t0 = t0;
  const std::size_t first = plan.segment_at(t0);
  s.omega = segs[first].spec.omega;
  for (std::size_t i = first; i < segs.size(); ++i)
    if (std::abs(segs[i].spec.omega - s.omega) > 1e-12 * s.omega)
      throw InputError("capturability: the COG height changes over the walk (the capture point needs one omega)");
  const plan::PlanState st = plan.at(t0);
  for (int a = 0; a < 2; ++a) s.xi0(a) = st.axis[a].x + st.axis[a].v / s.omega;
  const std::size_t n = walk.steps.size();
  s.single_support = limits.single_support;
  for (std::size_t i = first; i < segs.size(); ++i) {
    const double b = segs[i].t_start;
    const double e = i + 1 < segs.size() ? segs[i + 1].t_start : plan.t_end();
    std::vector<int> feet = sim::feet_in_contact(segs[i], i, n);
    // a landing: a double support onto a foot that was in the air (not the weight shift
    // onto the second foot of the initial rest)
    const auto on_before = [&](int step) {
      const std::vector<int> prev = sim::feet_in_contact(segs[i - 1], i - 1, n);
      return std::find(prev.begin(), prev.end(), step) != prev.end();
    };
    SchedulePhase ph{b, e, feet, segs[i].spec.phase == plan::Phase::SS, -1};
    if (i == first) s.stance = feet;
    else if (segs[i].spec.phase == plan::Phase::DS && !on_before(segs[i].spec.step)) {
      s.landings.push_back(segs[i].spec.step);
      ph.landing = segs[i].spec.step;
    }
    s.phases.push_back(std::move(ph));
  }
  const std::vector<double> land = sim::landing_times(plan, n);
  s.feet.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    ScheduleFoot& f = s.feet[k];
    const plan::Step& step = walk.steps[k];
    f.nominal = step.position.head<2>();
    f.landing = land[k];
    const sim::Polygon sole = sim::sole_polygon(robot, step);
    for (int a = 0; a < 2; ++a) f.sole[a] = {INFINITY, -INFINITY};
    for (const auto& v : sole.vertices())
      for (int a = 0; a < 2; ++a)
        f.sole[a] = {std::min(f.sole[a][0], v(a) - f.nominal(a)), std::max(f.sole[a][1], v(a) - f.nominal(a))};
    for (int a = 0; a < 2; ++a) f.range[a] = {f.nominal(a), f.nominal(a)};
  }
  // a step may move when it lands after t0 and no sooner than the lock (the closed loop:
  // locked when landing - t < lock; 1 ns of slack keeps the envelope on the permissive side)
  double stretch = 0;  // how much later each landing can be, every single support before it at its longest
  std::size_t next_phase = 0;
  for (int k : s.landings) {
    ScheduleFoot& f = s.feet[std::size_t(k)];
    for (; next_phase < s.phases.size() && s.phases[next_phase].t_begin < f.landing; ++next_phase) {
      const SchedulePhase& ph = s.phases[next_phase];
      if (ph.single && limits.single_support) stretch += std::max(0.0, (*limits.single_support)[1] - (ph.t_end - ph.t_begin));
    }
    f.moves = f.landing + stretch - t0 >= limits.lock - 1e-9;
    if (!f.moves) continue;
    const double d = limits.max_deviation ? *limits.max_deviation : INFINITY;
    for (int a = 0; a < 2; ++a) f.range[a] = {f.nominal(a) - d, f.nominal(a) + d};
  }
  // the difference intervals of every landing step with the one before it
  std::vector<react::StepRow> rows;
  for (int k : s.landings) {
    if (k < 1) continue;
    auto& step = s.feet[std::size_t(k)].step;
    if (limits.max_step) step = {Interval{-*limits.max_step, *limits.max_step}, Interval{-*limits.max_step, *limits.max_step}};
    if (!limits.step_limits) continue;
    rows.clear();
    react::append_step_rows(*limits.step_limits, walk, k, rows);
    for (const react::StepRow& r : rows)
      for (int a = 0; a < 2; ++a) {
        if (!(std::abs(std::abs(r.n(a)) - 1.0) <= 1e-12)) continue;  // not along axis a: left out
        const double sign = r.n(a) > 0 ? 1.0 : -1.0;  // lo <= sign d_a <= hi
        const Interval iv = sign > 0 ? Interval{r.lo, r.hi} : Interval{-r.hi, -r.lo};
        step[a] = {std::max(step[a][0], iv[0]), std::min(step[a][1], iv[1])};
      }
  }
  return s;
}

}  // namespace gaitkit::capture
