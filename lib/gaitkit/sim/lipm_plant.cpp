#include "gaitkit/sim/lipm_plant.h"

#include <algorithm>
#include <cmath>

#include "gaitkit/sim/contact.h"

namespace gaitkit::sim {

LipmPlant::LipmPlant(const robot::Robot& robot, double dt, const SensorSetup& sensors)
    : robot_(robot), dt_(dt), mass_(robot.mass), setup_(sensors), noise_(sensors, dt) {}

void LipmPlant::reset(const plan::Footsteps& walk, const plan::Plan& plan) {
  noise_ = SensorNoise(setup_, dt_);
  follow(walk, plan);
  k_ = 0;
  truth_ = {};
  const plan::PlanState s0 = plan_->at(0);
  for (int a = 0; a < 2; ++a) truth_.x[a] = s0.axis[a].x, truth_.v[a] = s0.axis[a].v, truth_.zmp[a] = s0.axis[a].p;
}

void LipmPlant::follow(const plan::Footsteps& walk, const plan::Plan& plan) {
  walk_ = &walk;
  plan_ = &plan;
  support_stale_ = true;
}

void LipmPlant::update_support(std::size_t segment) {
  const std::vector<int> feet = feet_in_contact(plan_->segments()[segment], segment, walk_->steps.size());
  polygon_ = support_polygon(robot_, *walk_, feet);
  on_ = feet_by_side(*walk_, feet);
  for (int sd = 0; sd < 2; ++sd) sensor_[sd] = on_[sd] ? sensor_position(robot_, *on_[sd]) : Eigen::Vector3d::Zero();
  support_segment_ = segment;
  // where segment_at would move on: the next segment's start (not t_end(), which may differ
  // from it by a rounding error)
  segment_end_ = segment + 1 < plan_->segments().size() ? plan_->segments()[segment + 1].t_start : INFINITY;
  support_stale_ = false;
}

const SensorReadings& LipmPlant::measure(const Eigen::Vector3d& push) {
  const double t = double(k_) * dt_;
  const double tq = std::min(t, plan_->t_end());
  // the segment of t (a boundary belongs to the segment starting there): searched only
  // when t reaches the end of the current one, or the walk changed
  if (support_stale_ || !(tq < segment_end_)) {
    const std::size_t segment = plan_->segment_at(tq);
    if (segment != support_segment_ || support_stale_) update_support(segment);
  }
  const double w = plan_->segments()[support_segment_].spec.omega;
  omega_ = w;
  const auto& x = truth_.x;
  const auto& p = truth_.zmp;  // realised over the last period
  for (int a = 0; a < 2; ++a) truth_.a[a] = w * w * (x[a] - p[a]) + push(a) / mass_;
  const Eigen::Vector3d ground(mass_ * w * w * (x[0] - p[0]), mass_ * w * w * (x[1] - p[1]), mass_ * walk_->gravity);
  // The ground reaction split between the feet: the ZMP as a convex combination of the
  // foot origins (projected on the segment between them in double support).
  const auto& on = on_;
  const Eigen::Vector2d p2(p[0], p[1]);
  std::array<double, 2> share{on[0] ? 1.0 : 0.0, on[1] ? 1.0 : 0.0};  // right, left
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // of the shares: p2 - centre is the CoP offset
  if (on[0] && on[1]) {
    const Eigen::Vector2d o0 = on[0]->position.head<2>(), o1 = on[1]->position.head<2>();
    const double l2 = (o1 - o0).squaredNorm();
    const double lam = l2 > 0 ? std::clamp((p2 - o0).dot(o1 - o0) / l2, 0.0, 1.0) : 0.5;
    share = {1 - lam, lam};
    centre = (share[0] * o0) + (share[1] * o1);
  }
  std::array<Wrench, 2> wrench;  // a foot in the air carries nothing
  for (int sd = 0; sd < 2; ++sd) {
    if (!on[sd]) continue;
    const Eigen::Vector2d base = on[sd]->position.head<2>();
    const Eigen::Vector2d off = on[0] && on[1] ? Eigen::Vector2d(p2 - centre) : Eigen::Vector2d(p2 - base);
    const Eigen::Vector3d cop(base.x() + off.x(), base.y() + off.y(), on[sd]->position.z());
    wrench[sd] = wrench_at_sensor(share[sd] * ground, cop, sensor_[sd]);
  }
  noise_.measure(wrench[0], wrench[1], Eigen::Vector3d(truth_.a[0], truth_.a[1], 0.0), readings_);
  readings_.com = truth_.x;  // the LIPM robot knows its COG exactly
  readings_.com_velocity = truth_.v;
  return readings_;
}

void LipmPlant::advance(const ZmpCommand& cmd, const Eigen::Vector3d& push) {
  const Eigen::Vector2d p_sat = polygon_.project(Eigen::Vector2d(cmd.p[0], cmd.p[1]));
  if (step_.omega() != omega_) step_ = lipm::ExactStep(omega_, dt_);  // (13) over one period
  for (int a = 0; a < 2; ++a) {
    lipm::Poly zp = realised_zmp(cmd, a, p_sat(a));
    zp.c[0] -= push(a) / (mass_ * omega_ * omega_);
    const lipm::AxisState e = step_(zp, truth_.x[a], truth_.v[a]);
    truth_.x[a] = e.x;
    truth_.v[a] = e.v;
    truth_.zmp[a] = p_sat(a);
  }
  ++k_;
}

}  // namespace gaitkit::sim
