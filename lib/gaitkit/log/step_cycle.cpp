#include "gaitkit/log/step_cycle.h"

#include <algorithm>

namespace gaitkit::log {

StepCycle step_cycle_at(const plan::Plan& plan, double t) {
  StepCycle c;
  const double tq = std::clamp(t, plan.t_begin(), plan.t_end());
  const auto& segs = plan.segments();
  const std::size_t i = plan.segment_at(tq);
  c.phase = segs[i].spec.phase;
  c.phase_fraction = segs[i].spec.duration > 0 ? std::clamp((tq - segs[i].t_start) / segs[i].spec.duration, 0.0, 1.0) : 0.0;
  if (c.phase == plan::Phase::Rest) return c;  // standing: no step cycle
  for (std::size_t j = i + 1; j-- > 0;) {
    if (segs[j].spec.phase != plan::Phase::SS) continue;
    double cycle = segs[j].spec.duration;
    if (j + 1 < segs.size() && segs[j + 1].spec.phase == plan::Phase::DS) cycle += segs[j + 1].spec.duration;
    c.step = segs[j].spec.step;
    c.cycle_time = tq - segs[j].t_start;
    c.cycle_fraction = cycle > 0 ? c.cycle_time / cycle : 0.0;
    break;
  }
  return c;
}

}  // namespace gaitkit::log
