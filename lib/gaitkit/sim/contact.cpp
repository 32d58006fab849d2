#include "gaitkit/sim/contact.h"

#include <cmath>

namespace gaitkit::sim {

std::vector<int> feet_in_contact(const plan::Segment& seg, std::size_t index, std::size_t n_steps) {
  switch (seg.spec.phase) {
    case plan::Phase::SS: return {seg.spec.step};
    case plan::Phase::DS: return {seg.spec.step - 1, seg.spec.step};
    default: return index == 0 ? std::vector<int>{0, 1} : std::vector<int>{int(n_steps) - 2, int(n_steps) - 1};
  }
}

std::array<const plan::Step*, 2> feet_by_side(const plan::Footsteps& walk, const std::vector<int>& feet) {
  std::array<const plan::Step*, 2> on{nullptr, nullptr};
  for (int k : feet) on[side_index(walk.steps[std::size_t(k)].side)] = &walk.steps[std::size_t(k)];
  return on;
}

std::vector<double> landing_times(const plan::Plan& p, std::size_t n_steps) {
  std::vector<double> t(n_steps, -INFINITY);
  for (const auto& s : p.segments())
    if (s.spec.phase == plan::Phase::DS && s.spec.step >= 0 && t[std::size_t(s.spec.step)] == -INFINITY)
      t[std::size_t(s.spec.step)] = s.t_start;
  return t;
}

double sensor_height(const robot::Robot& r, robot::Side s) {
  const robot::FtSensor* ft = r.ft_sensor(s);
  return ft ? ft->height : r.foot(s).ankle_height();
}

Eigen::Vector3d sensor_position(const robot::Robot& r, const plan::Step& step) {
  return {step.position.x(), step.position.y(), step.position.z() + sensor_height(r, robot::side_of(step.side))};
}

Polygon sole_polygon(const robot::Robot& r, const plan::Step& step) {
  const robot::Foot& f = r.foot(robot::side_of(step.side));
  return Polygon::rectangle(step.position.head<2>(), step.yaw, f.bounds_x[0], f.bounds_x[1], f.bounds_y[0],
                            f.bounds_y[1]);
}

Polygon support_polygon(const robot::Robot& r, const plan::Footsteps& walk, const std::vector<int>& feet) {
  std::vector<Eigen::Vector2d> pts;
  for (int k : feet) {
    const Polygon sole = sole_polygon(r, walk.steps[std::size_t(k)]);  // (not a range-for over a temporary's member)
    pts.insert(pts.end(), sole.vertices().begin(), sole.vertices().end());
  }
  return Polygon::hull(pts);
}

}  // namespace gaitkit::sim
