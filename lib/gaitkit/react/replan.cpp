#include "gaitkit/react/replan.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "gaitkit/io/error.h"
#include "gaitkit/io/plausible.h"
#include "gaitkit/plan/layout.h"

namespace gaitkit::react {

namespace {
constexpr double kTimeTol = 1e-9;
}  // namespace

std::string format_time(double t) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", t);
  return b;
}

void check_inside_walk(const plan::Plan& plan, double t) {
  if (!(t >= plan.t_begin() && t < plan.t_end()))
    throw InputError("t = " + format_time(t) + " s is outside the walk [" + format_time(plan.t_begin()) + ", " +
                     format_time(plan.t_end()) + ")");
}

plan::Plan replan_from(const plan::Footsteps& walk, const plan::Footsteps& previous, const plan::Plan& current, double t,
                       const plan::ComState& x_at) {
  check_inside_walk(current, t);
  std::vector<plan::SegmentSpec> specs = plan::layout(walk);
  const std::vector<plan::SegmentSpec> old = plan::layout(previous);
  if (specs.size() != old.size()) throw InputError(walk.source + ": the modified walk has a different segment layout");
  // The segment containing t, by the walk's own timing.
  std::vector<double> t0(specs.size());
  double acc = current.t_begin();
  for (std::size_t i = 0; i < specs.size(); ++i) t0[i] = acc, acc += specs[i].duration;
  std::size_t j = 0;
  while (j + 1 < specs.size() && t >= t0[j + 1]) ++j;
  // A remainder shorter than this is merged into the next segment (a bump on a vanishing
  // interval would be ill-conditioned).
  if (t0[j] + specs[j].duration - t < 1e-6 && j + 1 < specs.size()) ++j;
  if (j + 1 >= specs.size())
    throw InputError("t = " + format_time(t) + " s is in the final rest segment, nothing is left to re-plan");
  // Past ZMP points cannot change.
  for (std::size_t i = 0; i <= j; ++i) {
    const bool start_changed = (specs[i].zmp_start.head<2>() - old[i].zmp_start.head<2>()).norm() > 1e-12;
    const bool end_changed = i < j && (specs[i].zmp_end.head<2>() - old[i].zmp_end.head<2>()).norm() > 1e-12;
    if (start_changed || end_changed)
      throw InputError("t = " + format_time(t) + " s: the change moves a ZMP point of segment " + std::to_string(i) +
                       ", which was already used before t (its step has landed)");
  }
  const plan::PlanState now = current.at(t);
  const plan::Segment& cur = current.segments()[now.segment];
  const double elapsed = std::max(0.0, t - t0[j]);
  plan::SegmentSpec& rem = specs[j];
  const double frac = elapsed / rem.duration;
  rem.duration -= elapsed;
  rem.com_z_start = rem.com_z_start + (rem.com_z_end - rem.com_z_start) * frac;
  for (int a = 0; a < 2; ++a) {
    const double pdot = cur.axis[a].zmp().d1(t - cur.t_start);
    rem.zmp_start(a) = now.axis[a].p;
    rem.zmp[a] = lipm::zmp_cubic(now.axis[a].p, pdot, rem.zmp_end(a), 0.0, rem.duration);
  }
  std::vector<plan::SegmentSpec> tail(specs.begin() + long(j), specs.end());
  const Eigen::Vector2d xf = tail.back().zmp_end.head<2>();
  return plan::solve_rest_to_rest(std::move(tail), t, x_at, xf, current.gravity(), current.start_phase());
}

plan::Plan splice(const plan::Plan& before, double t, const plan::Plan& after) {
  std::vector<plan::Segment> segs;
  for (const plan::Segment& s : before.segments()) {
    if (s.t_start >= t - kTimeTol) break;
    plan::Segment c = s;
    if (s.t_end() > t) {
      c.spec.duration = t - s.t_start;
      const double frac = c.spec.duration / s.spec.duration;
      c.spec.com_z_end = s.spec.com_z_start + (s.spec.com_z_end - s.spec.com_z_start) * frac;
      for (int a = 0; a < 2; ++a) {
        c.axis[a] = s.axis[a].truncated(c.spec.duration);
        c.spec.zmp_end(a) = c.axis[a].zmp()(c.spec.duration);
      }
    }
    segs.push_back(c);
  }
  for (const plan::Segment& s : after.segments()) segs.push_back(s);
  return plan::Plan(std::move(segs), before.gravity(), before.start_phase());
}

StepChange parse_step_change(const std::string& text) {
  StepChange c;
  const auto colon = text.find(':');
  auto bad = [&](const std::string& why) -> InputError {
    return InputError("step change '" + text + "': " + why + " (expected K:x=..,y=..[,z=..][,yaw=..])");
  };
  if (colon == std::string::npos) throw bad("missing ':'");
  const std::string idx = text.substr(0, colon);
  auto r = std::from_chars(idx.data(), idx.data() + idx.size(), c.step);
  if (r.ec != std::errc() || r.ptr != idx.data() + idx.size() || c.step < 0) throw bad("bad step index '" + idx + "'");
  std::string rest = text.substr(colon + 1);
  if (rest.empty()) throw bad("nothing to change");
  std::size_t pos = 0;
  while (pos <= rest.size()) {
    const auto comma = rest.find(',', pos);
    const std::string item = rest.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw bad("'" + item + "' is not key=value");
    const std::string key = item.substr(0, eq), val = item.substr(eq + 1);
    double v = 0;
    auto rv = std::from_chars(val.data(), val.data() + val.size(), v);
    if (rv.ec != std::errc() || rv.ptr != val.data() + val.size() || !std::isfinite(v))
      throw bad("'" + val + "' is not a number");
    if (key == "x") c.x = v;
    else if (key == "y") c.y = v;
    else if (key == "z") c.z = v;
    else if (key == "yaw") {
      c.yaw = v;
      io::check_plausible_angle("step change '" + text + "': yaw", v);
    } else throw bad("unknown key '" + key + "'");
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return c;
}

plan::Footsteps apply_change(const plan::Footsteps& walk, const StepChange& change) {
  if (change.step < 0 || change.step >= int(walk.steps.size()))
    throw InputError("step " + std::to_string(change.step) + " does not exist (the walk has " +
                     std::to_string(walk.steps.size()) + " steps, 0.." + std::to_string(walk.steps.size() - 1) + ")");
  plan::Footsteps f = walk;
  plan::Step& s = f.steps[change.step];
  if (change.x) s.position.x() = *change.x;
  if (change.y) s.position.y() = *change.y;
  if (change.z) s.position.z() = *change.z;
  if (change.yaw) s.yaw = *change.yaw;
  return f;
}

}  // namespace gaitkit::react
