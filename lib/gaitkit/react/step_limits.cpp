#include "gaitkit/react/step_limits.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace gaitkit::react {

const char* to_string(StepRowKind k) {
  switch (k) {
    case StepRowKind::Width: return "width";
    case StepRowKind::Length: return "length";
    default: return "reach";
  }
}

double default_min_step_width(const robot::Robot& robot) {
  const auto& right = robot.foot(robot::Side::Right).bounds_y;
  const auto& left = robot.foot(robot::Side::Left).bounds_y;
  // the left foot at +y of the right one: the right sole's +y edge against the left's -y edge
  return right[1] - left[0] + kDefaultSoleGap;
}

StepLimits step_limits(const robot::Robot& robot) {
  StepLimits l;
  l.min_width = robot.min_step_width ? *robot.min_step_width : default_min_step_width(robot);
  l.max_length = robot.max_step_length;
  l.max_width = robot.max_step_width;
  l.max_step = robot.max_step;
  for (robot::Side s : robot::kSides) l.soles[robot::index(s)] = {robot.foot(s).bounds_x, robot.foot(s).bounds_y};
  return l;
}

namespace {

// Support function of the sole of `step` about its position: max over its corners of u.c.
double support(const StepLimits& l, const plan::Step& step, const Eigen::Vector2d& u) {
  const auto& b = l.soles[robot::index(robot::side_of(step.side))];
  const Eigen::Vector2d v = Eigen::Rotation2Dd(-step.yaw) * u;  // u in the sole's axes
  return std::max(v.x() * b[0][0], v.x() * b[0][1]) + std::max(v.y() * b[1][0], v.y() * b[1][1]);
}

}  // namespace

void append_step_rows(const StepLimits& l, const plan::Footsteps& walk, int k, std::vector<StepRow>& out) {
  if (k <= 0 || k >= int(walk.steps.size())) return;
  const plan::Step &from = walk.steps[std::size_t(k - 1)], &to = walk.steps[std::size_t(k)];
  const Eigen::Vector2d ex(std::cos(from.yaw), std::sin(from.yaw)), ey(-ex.y(), ex.x());
  constexpr double inf = INFINITY;
  if (from.side != plan::Side::Unspecified && to.side != plan::Side::Unspecified && from.side != to.side) {
    const Eigen::Vector2d n = to.side == plan::Side::Left ? ey : Eigen::Vector2d(-ey);
    const double clear = support(l, from, n) + support(l, to, -n);
    out.push_back({k, StepRowKind::Width, n, std::max(l.min_width, clear), l.max_width ? *l.max_width : inf});
  }
  if (l.max_length) out.push_back({k, StepRowKind::Length, ex, -*l.max_length, *l.max_length});
  if (l.max_step) {
    const double r = *l.max_step * std::cos(std::numbers::pi / kReachPolygonSides);
    for (int j = 0; j < kReachPolygonSides / 2; ++j) {  // opposite normals share a two-sided row
      const double phi = from.yaw + j * 2 * std::numbers::pi / kReachPolygonSides;
      out.push_back({k, StepRowKind::Reach, Eigen::Vector2d(std::cos(phi), std::sin(phi)), -r, r});
    }
  }
}

double row_violation(const StepRow& r, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const double v = r.n.dot(b - a);
  return std::max(r.lo - v, v - r.hi);
}

}  // namespace gaitkit::react
