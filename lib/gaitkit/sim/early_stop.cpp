#include "gaitkit/sim/early_stop.h"

#include <algorithm>
#include <cmath>

#include "gaitkit/sim/closed_loop.h"
#include "gaitkit/sim/contact.h"

namespace gaitkit::sim {

namespace {
double sq(double d) { return d * d; }
bool ideal_channel(const ChannelNoise& n) { return n.std == 0 && n.bias == 0 && n.delay == 0; }
}  // namespace

DeviationModel::DeviationModel(double omega, double dt, const control::FeedbackGains& k, double lpf_gain)
    : w_(omega), dt_(dt), ch_(std::cosh(omega * dt)), sh_(std::sinh(omega * dt)), mu_(1.0 - lpf_gain), k_(k) {}

// The LIPM over dt from (x, v) under the ZMP c0 + c1 tau (13): x = c0 + c1 tau + V cosh + W sinh.
void DeviationModel::step(Deviation& s) const {
  const double u = k_.k1 * s.x + k_.k2 * s.v + k_.k3 * (s.pd + s.pf);
  const double V = s.x - s.pd, W = (s.v - u) / w_;
  s.x = s.pd + u * dt_ + V * ch_ + W * sh_;
  s.v = u + w_ * (V * sh_ + W * ch_);
  s.pd += u * dt_;
  s.pf *= mu_;
}

void DeviationModel::step_held(Deviation& s, double x_T, double v_T, double p_T) const {
  const double u = k_.k1 * s.x + k_.k2 * s.v + k_.k3 * (s.pd + s.pf);
  const double p = p_T + s.pd, X = x_T + s.x, V = v_T + s.v;
  s.x = p + (X - p) * ch_ + V * sh_ / w_ - x_T;
  s.v = w_ * (X - p) * sh_ + V * ch_ - v_T;
  s.pd += u * dt_;
  s.pf *= mu_;
}

DecisionMargins::DecisionMargins(const plan::Footsteps& walk, const plan::Plan& plan, const robot::Robot& robot,
                                 double dt_, std::size_t n_ticks, std::size_t first, bool stored)
    : dt(dt_), walk_(walk), plan_(plan), robot_(robot), first_(first), n_ticks_(n_ticks), stored_(stored) {
  regions_.resize(plan_.segments().size());
  const std::vector<double> land = landing_times(plan_, walk_.steps.size());
  last_landing_ = land.empty() ? -INFINITY : land.back();
  const plan::PlanState T = plan_.terminal();
  for (int a = 0; a < 2; ++a) x_T[a] = T.axis[a].x, v_T[a] = T.axis[a].v, p_T[a] = T.axis[a].p;
  const int n = int(walk_.steps.size());
  final_polygon =
      n >= 2 ? region_of(support_polygon(robot_, walk_, {n - 2, n - 1})).depth(Eigen::Vector2d(x_T[0], x_T[1])) : -INFINITY;
  sampler_.emplace(plan_, dt, first_);
  sampled_ = first_;
  ideal_ = T;
  if (stored_) {
    ticks_.reserve(n_ticks > first ? n_ticks - first : 0);
    for (std::size_t k = first_; k < n_ticks_; ++k) ticks_.push_back(stream(k));
  }
}

DecisionMargins::Region DecisionMargins::region_of(const Polygon& poly) {
  Region r;
  const auto& v = poly.vertices();
  r.lo = Eigen::Vector2d::Constant(INFINITY), r.hi = Eigen::Vector2d::Constant(-INFINITY);
  for (const auto& p : v) r.lo = r.lo.cwiseMin(p), r.hi = r.hi.cwiseMax(p);
  if (v.size() < 3) {  // no interior: every depth is -inf
    r.normal.push_back(Eigen::Vector2d::Zero());
    r.offset.push_back(-INFINITY);
    return r;
  }
  for (std::size_t i = 0; i < v.size(); ++i) {  // counter-clockwise: the inside is on the left
    const Eigen::Vector2d d = v[(i + 1) % v.size()] - v[i];
    const Eigen::Vector2d n = Eigen::Vector2d(d.y(), -d.x()) / d.norm();  // outward
    r.normal.push_back(n);
    r.offset.push_back(n.dot(v[i]));
  }
  return r;
}

double DecisionMargins::Region::depth(const Eigen::Vector2d& p) const {
  double d = INFINITY;
  for (std::size_t i = 0; i < normal.size(); ++i) d = std::min(d, offset[i] - normal[i].dot(p));
  return d;
}

const DecisionMargins::Region& DecisionMargins::region(std::size_t s) const {
  if (!regions_[s])
    regions_[s] = region_of(support_polygon(robot_, walk_, feet_in_contact(plan_.segments()[s], s, walk_.steps.size())));
  return *regions_[s];
}

const DecisionMargins::Tick& DecisionMargins::stream(std::size_t k) const {
  // the plan's state at t_k (after its end: the terminal state, held)
  if (double(k) * dt < plan_.t_end())
    while (sampled_ <= k && sampler_->next(ideal_)) ++sampled_;
  else
    ideal_ = plan_.terminal();
  current_ = compute(k, ideal_);
  return current_;
}

DecisionMargins::Tick DecisionMargins::compute(std::size_t k, const plan::PlanState& id) const {
  const double t = double(k) * dt;
  // the segment of the tick exactly as the loop and the plant find it (the sampler may
  // put a tick a rounding error off a boundary on the other side; the state is
  // continuous there, the support is not)
  const std::size_t seg = plan_.segment_at(std::min(t, plan_.t_end()));
  const plan::Segment& s = plan_.segments()[seg];
  const Region& r = region(seg);
  const Eigen::Vector2d p(id.axis[0].p, id.axis[1].p);
  const double w = s.spec.omega;
  Tick m;
  m.saturation = r.depth(p);
  for (int a = 0; a < 2; ++a) m.lower[a] = std::min(0.0, r.lo(a) - p(a)), m.upper[a] = std::max(0.0, r.hi(a) - p(a));
  m.can_replan = t < plan_.t_end() && s.spec.phase != plan::Phase::Rest;
  m.capture = INFINITY;
  if (t >= last_landing_ && last_landing_ > -INFINITY && k + 1 != n_ticks_)
    m.capture = r.depth(Eigen::Vector2d(id.axis[0].x + id.axis[0].v / w, id.axis[1].x + id.axis[1].v / w));
  return m;
}

bool early_stop_applies(const plan::Plan& plan, const SimConfig& cfg) {
  if (!ideal_channel(cfg.sensors.force) || !ideal_channel(cfg.sensors.imu)) return false;
  if (cfg.strategy == Strategy::None || cfg.limit_poles || plan.t_begin() != 0) return false;
  const double w = plan.segments().front().spec.omega;
  return std::all_of(plan.segments().begin(), plan.segments().end(),
                     [&](const plan::Segment& s) { return s.spec.omega == w; });
}

bool decided_recovered(const DeviationModel& model, const DecisionMargins& margins, const RunSnapshot& now) {
  constexpr double s = kEarlyStopSlack;
  if (now.tick < margins.first() || now.tick >= margins.n_ticks()) return false;
  std::array<Deviation, 2> d = now.dev;
  const double w = model.omega();
  // the tick-independent limits, squared (|pd| < peak, |x_dis| < min(fall distance, peak))
  const double zmp_peak = std::sqrt(now.peak_zmp_dev2) - s, cog_max = std::min(now.fall_distance, now.peak_cog) - s;
  if (!(zmp_peak > 0 && cog_max > 0)) return false;
  const double zmp_peak2 = sq(zmp_peak), cog_max2 = sq(cog_max);
  for (std::size_t k = now.tick; k < margins.n_ticks(); ++k) {
    const DecisionMargins::Tick& m = margins.at(k);
    // the tick's ZMP deviation (= the command's: unsaturated) and COG deviation
    const double zmp2 = sq(d[0].pd) + sq(d[1].pd), cog2 = sq(d[0].x) + sq(d[1].x);
    if (!(zmp2 < zmp_peak2 && cog2 < cog_max2 && m.saturation > s && zmp2 < sq(m.saturation - s))) return false;
    if (now.stepping && m.can_replan)
      for (int a = 0; a < 2; ++a) {
        const double e = (d[a].x - d[a].pf) + d[a].v / w;
        if (!(m.lower[a] + s < e && e < m.upper[a] - s)) return false;
      }
    if (m.capture < INFINITY &&
        !(m.capture > s && sq(d[0].x + d[0].v / w) + sq(d[1].x + d[1].v / w) < sq(m.capture - s)))
      return false;
    const bool held = !(double(k) * margins.dt < margins.t_end());
    for (int a = 0; a < 2; ++a) {
      if (held)
        model.step_held(d[a], margins.x_T[a], margins.v_T[a], margins.p_T[a]);
      else
        model.step(d[a]);
    }
  }
  const double v_end = std::hypot(margins.v_T[0] + d[0].v, margins.v_T[1] + d[1].v);
  return v_end + s < kRestSpeed && std::hypot(d[0].x, d[1].x) + s < margins.final_polygon;
}

}  // namespace gaitkit::sim
