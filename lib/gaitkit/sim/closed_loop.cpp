#include "gaitkit/sim/closed_loop.h"

#include <algorithm>
#include <cmath>

#include "gaitkit/react/placement.h"

#include "gaitkit/control/disturbance.h"
#include "gaitkit/io/error.h"
#include "gaitkit/io/json.h"
#include "gaitkit/io/text.h"
#include "gaitkit/io/time_grid.h"
#include "gaitkit/sim/contact.h"
#include "gaitkit/sim/lipm_plant.h"
#include "gaitkit/react/replan.h"
#include "gaitkit/sim/reach.h"

namespace gaitkit::sim {

const char* to_string(Strategy s) {
  switch (s) {
    case Strategy::Combined: return "combined";
    case Strategy::Feedback: return "feedback";
    case Strategy::Step: return "step";
    case Strategy::Timing: return "timing";
    default: return "none";
  }
}

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::Recovered: return "recovered";
    case Outcome::Infeasible: return "infeasible";
    default: return "fell";
  }
}

Strategy strategy_from_string(const std::string& s) {
  for (Strategy k : {Strategy::Combined, Strategy::Feedback, Strategy::Step, Strategy::None, Strategy::Timing})
    if (s == to_string(k)) return k;
  throw InputError("unknown strategy '" + s + "': expected combined, feedback, step, none or timing");
}

void check_control_period(const plan::Plan& plan, double dt) {
  if (!(dt > 0)) throw InputError("the control period must be positive");
  for (const auto& s : plan.segments()) {
    const double r = s.spec.duration / dt;
    if (std::abs(r - std::round(r)) > 1e-6)
      throw InputError("the control period " + io::format_number(dt) + " s does not divide the " +
                       plan::to_string(s.spec.phase) + " phase of " + io::format_number(s.spec.duration) + " s");
  }
}

namespace {
double sq(double d) { return d * d; }
}  // namespace

ClosedLoop::ClosedLoop(const plan::Footsteps& walk, const robot::Robot& robot, const SimConfig& cfg)
    : walk0_(walk), robot_(robot), cfg_(cfg), mass_(robot.mass), gravity_(walk.gravity) {
  if (walk.phase != plan::StartPhase::Rest)
    io::fail(walk.source, io::Json::json_pointer("/start/phase"), "a closed-loop simulation needs a \"rest\" walk");
  if (!(robot.mass > 0)) throw InputError("robot: mass must be positive");
  const plan::Plan plan = plan::plan_analytic(walk0_);
  check_control_period(plan, cfg.dt);
  grid_.emplace(cfg.dt);
  const double w_nominal = plan.segments().front().spec.omega;
  poles_ = cfg.poles ? *cfg.poles : control::Poles{-0.5, -w_nominal, -20.0};
  // limit poles {0, -w, -inf} (10): applied as the ZMP law itself, p_dis = x0 + v0/w
  // Sampled-data gains realising the poles exactly at this control period; (9) as dt -> 0.
  gains_ = control::sampled_gains_for_poles(cfg.limit_poles ? control::Poles{-1e-3, -w_nominal, -1e3} : poles_,
                                            w_nominal, cfg.dt);  // ERRATA E1
  if (cfg.limit_poles) poles_ = {0.0, -w_nominal, -INFINITY};
  use_feedback_ = cfg.strategy != Strategy::None;
  use_stepping_ = cfg.strategy == Strategy::Combined || cfg.strategy == Strategy::Step || cfg.strategy == Strategy::Timing;
  timing_ = {cfg.dt, cfg.lock, cfg.window, single_support_durations(plan, walk.steps.size()), cfg.timing};
  reaction_.window = cfg.window;
  reaction_.mass = mass_;
  reaction_.placement.max_deviation = cfg.max_deviation;
  if (cfg.step_limits) reaction_.placement.limits = react::step_limits(robot);
  feasibility_.robot = &robot_;
  walk0_violations_ = check_feasibility(walk0_, nullptr, feasibility_).violations;
  feasibility_.context = "after the reactive steps";
  for (const auto& st : walk0_.steps) reaction_.reach_reference.push_back(st.position.head<2>());
  plan_ = plan;
  n_ticks_ = std::size_t(std::llround((plan.t_end() + cfg.settle) / cfg.dt)) + 1;
  early_stop_applies_ = sim::early_stop_applies(plan, cfg);
  if (early_stop_applies_) deviation_ = DeviationModel(w_nominal, cfg.dt, gains_, control::LowPass(cfg.lpf_cutoff, cfg.dt).gain());
}



void ClosedLoop::reset(Plant& plant) {
  walk_ = walk0_;  // (no JSON tree: the working copy is re-planned often)
  if (plan_version_ != 0) plan_ = plan::plan_analytic(walk_);
  plan_version_ = 1;
  land_ = landing_times(plan_, walk_.steps.size());
  last_replan_ = -INFINITY;
  judge_ = true;
  lpf_ = control::LowPass(cfg_.lpf_cutoff, cfg_.dt);  // (25), ERRATA E10
  pd_ = {0, 0};
  support_segment_ = std::size_t(-1);
  support_version_ = 0;
  res_ = SimResult{};
  res_.poles = poles_;
  res_.plant = plant.name();
  peak_zmp_dev2_ = 0;
  tracking_sum2_ = 0;
  zmp_inside_ = 0;
  tk_ = Tick{};
  plant.reset(walk_, plan_);
}

SimResult ClosedLoop::run(Plant& plant, const std::optional<SimPush>& push, const TickSink& sink,
                          const RunOptions& options) {
  start(plant);
  return finish(plant, push, sink, options);
}

void ClosedLoop::start(Plant& plant) {
  reset(plant);
  next_tick_ = 0;
}

// One control tick at t = k dt; true when it ends the run (a fall, or the last tick). The
// push's force is held over the period [t, t + dt): its mean over the period, so that the
// ticks deliver the push's impulse.
bool ClosedLoop::tick(Plant& plant, std::size_t k, const std::optional<SimPush>& push, const TickSink& sink) {
  const double t = double(k) * cfg_.dt;
  const Eigen::Vector3d F = push ? push->applied_force(k, cfg_.dt) : Eigen::Vector3d::Zero();
  measure(plant, t, F);
  estimate();
  select();
  react(plant, t);
  feedback();
  actuate(plant, t, F);
  const double t_reported = grid_->at(std::int64_t(k));  // k dt at dt's precision
  log(plant, t, sink ? t_reported : t, F, sink);
  res_.ticks = k + 1;
  next_tick_ = k + 1;
  if (judge_ && judge(plant, t, k + 1 == n_ticks_)) {
    res_.fall_time = t_reported;
    return true;
  }
  return k + 1 == n_ticks_;
}

void ClosedLoop::run_undisturbed_to(Plant& plant, std::size_t tick_end) {
  while (next_tick_ < std::min(tick_end, n_ticks_) && !res_.fall_time) tick(plant, next_tick_, std::nullopt, {});
}

SimResult ClosedLoop::finish(Plant& plant, const std::optional<SimPush>& push, const TickSink& sink,
                             const RunOptions& options) {
  // early stop: checked every kCheckTicks ticks once the push is over (the applied force is
  // exactly zero over every period starting at or after its end)
  constexpr std::size_t kCheckTicks = 10;
  // (the prediction behind the early stop is exact on the LIPM plant only: elsewhere every
  // run goes to its end)
  const bool early = options.early_stop && early_stop_applies_ && plant.is_exact_lipm();
  const double push_over = push ? push->end() : 0.0;
  std::size_t next_check = 0;
  bool decided_recovered = false;
  const std::size_t last = options.tick_limit ? std::min(options.tick_limit, n_ticks_) : n_ticks_;
  judge_ = options.judge;
  while (!res_.fall_time && next_tick_ < last) {
    if (tick(plant, next_tick_, push, sink)) break;
    const std::size_t k = next_tick_;  // the next tick
    if (early && k >= next_check && double(k) * cfg_.dt >= push_over) {
      next_check = k + kCheckTicks;
      if ((decided_recovered = decided(plant, k, options))) {
        res_.decided_at = grid_->at(std::int64_t(k));
        break;
      }
    }
  }
  res_.final_walk = walk_;
  if (res_.ticks > 0) {
    res_.com_tracking_rms = std::sqrt(tracking_sum2_ / double(res_.ticks));
    res_.zmp_inside_support_fraction = double(zmp_inside_) / double(res_.ticks);
  }
  bool at_rest = decided_recovered;
  if (!decided_recovered && !res_.fall_time) {
    const auto& x = plant.truth().x;
    const auto& v = plant.truth().v;
    const int n = int(walk_.steps.size());
    const Polygon final_poly = support_polygon(robot_, walk_, {n - 2, n - 1});
    at_rest = std::hypot(v[0], v[1]) < kRestSpeed && final_poly.contains(Eigen::Vector2d(x[0], x[1]));
    if (!at_rest) res_.fall_reason = "not-at-rest-at-end";
  }
  for (std::size_t s = 0; s < walk_.steps.size(); ++s) {
    const Eigen::Vector2d d = walk_.steps[s].position.head<2>() - walk0_.steps[s].position.head<2>();
    if (d.norm() > 0) res_.modified_steps.push_back({int(s), d});
  }
  res_.step_violations =
      res_.modified_steps.empty() ? walk0_violations_ : check_feasibility(walk_, nullptr, feasibility_).violations;
  res_.outcome = !res_.step_violations.empty() ? Outcome::Infeasible : at_rest ? Outcome::Recovered : Outcome::Fell;
  res_.recovered = res_.outcome == Outcome::Recovered;
  return res_;
}

// --- measure: the sensors, and the measured ZMP over the feet the walk has on the ground
void ClosedLoop::measure(Plant& plant, double t, const Eigen::Vector3d& push) {
  now_.tq = std::min(t, plan_.t_end());
  now_.ideal = plan_.at(now_.tq);
  now_.version = plan_version_;
  const plan::Segment& seg = plan_.segments()[now_.ideal.segment];
  now_.omega = seg.spec.omega;
  // the support polygon changes only with the segment or a re-plan
  if (now_.ideal.segment != support_segment_ || plan_version_ != support_version_) {
    feet_ = feet_in_contact(seg, now_.ideal.segment, walk_.steps.size());
    polygon_ = support_polygon(robot_, walk_, feet_);
    const auto on = feet_by_side(walk_, feet_);
    for (int sd = 0; sd < 2; ++sd) {
      contact_[sd] = on[sd] != nullptr;  // a foot in the air does not count
      sensor_[sd] = on[sd] ? sensor_position(robot_, *on[sd]) : Eigen::Vector3d::Zero();
    }
    support_segment_ = now_.ideal.segment;
    support_version_ = plan_version_;
  }
  const SensorReadings& r = plant.measure(push);
  tk_.x = plant.truth().x;  // the truth at t, for the log and the judge
  tk_.v = plant.truth().v;
  tk_.a = plant.truth().a;
  tk_.right = r.right;
  tk_.left = r.left;
  tk_.imu = r.imu;
  now_.x = r.com;
  now_.v = r.com_velocity;
  if (!measured_zmp(r.right, sensor_[0], r.left, sensor_[1], seg.spec.zmp_start.z(), now_.p_meas, contact_))
    now_.p_meas = Eigen::Vector2d(now_.ideal.axis[0].p, now_.ideal.axis[1].p);  // unloaded feet: no measurement
}

// --- estimate: (24)-(25), ERRATA E10; ZMP disturbance (26)-(27), ERRATA E11
void ClosedLoop::estimate() {
  tk_.fext_raw = control::external_force(mass_, tk_.imu, gravity_, tk_.right.force, tk_.left.force);
  tk_.fext = lpf_.update(tk_.fext_raw);
  const plan::Segment& seg = plan_.segments()[now_.ideal.segment];
  const Eigen::Vector3d base_ref(now_.ideal.axis[0].x, now_.ideal.axis[1].x, seg.spec.zmp_start.z() + seg.spec.height);
  const Eigen::Vector3d zmp_ref(now_.ideal.axis[0].p, now_.ideal.axis[1].p, seg.spec.zmp_start.z());
  now_.p_F = control::zmp_disturbance(base_ref, zmp_ref, tk_.fext, mass_, gravity_);
}

// --- select: (28), ERRATA E12, bounds of the support polygon about the ideal ZMP
void ClosedLoop::select() {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = Eigen::Vector2d::Constant(-INFINITY);
  for (const auto& vtx : polygon_.vertices()) lo = lo.cwiseMin(vtx), hi = hi.cwiseMax(vtx);
  for (int a = 0; a < 2; ++a) {
    const lipm::AxisState& id = now_.ideal.axis[a];
    now_.dis[a] = {now_.x[a] - id.x, now_.v[a] - id.v};
    now_.sel[a] = control::select(now_.dis[a](0), now_.dis[a](1), now_.p_F(a), now_.omega,
                                  std::min(0.0, lo(a) + cfg_.support_margin - id.p),
                                  std::max(0.0, hi(a) - cfg_.support_margin - id.p));
    if (cfg_.strategy == Strategy::Step && now_.sel[a].side != 0) now_.sel[a].alpha = 1.0;
  }
}

// --- react: the reactive step, within the reach
void ClosedLoop::react(Plant& plant, double t) {
  const bool out = now_.sel[0].alpha != 0 || now_.sel[1].alpha != 0;
  if (!use_stepping_ || !out || !(t < plan_.t_end()) ||
      plan_.segments()[now_.ideal.segment].spec.phase == plan::Phase::Rest ||
      t - last_replan_ < cfg_.replan_period - 1e-12)
    return;
  reaction_.locked = locked_steps(land_, t, cfg_.lock);
  std::array<Eigen::Vector2d, 2> shift;
  for (int a = 0; a < 2; ++a) {
    const double alpha = now_.sel[a].alpha;
    const Eigen::Vector2d& dis = now_.dis[a];
    shift[a] = cfg_.shift_selector ? Eigen::Vector2d(alpha * (dis(0) - now_.p_F(a)), alpha * dis(1))
                                   : Eigen::Vector2d(alpha * dis);
  }
  last_replan_ = t;
  std::optional<react::PushReaction> r = reactive_step_within_reach(walk_, plan_, t, shift, reaction_);
  if (cfg_.strategy == Strategy::Timing)
    if (std::optional<TimedStep> timed = adapt_step_timing(walk_, plan_, t, now_.ideal, shift, reaction_, r, timing_))
      if (timed->step) r = std::move(timed->step);
  if (!r) {
    ++res_.replans_refused;
    return;
  }
  if (r->share < 1) ++res_.replans_limited;
  walk_ = r->walk;
  plan_ = r->trajectory;
  ++plan_version_;
  land_ = landing_times(plan_, walk_.steps.size());
  ++res_.replans;
  res_.replan_times.push_back(grid_->at(std::int64_t(std::llround(t / cfg_.dt))));
  plant.follow(walk_, plan_);
}

// --- feedback (6)-(9), ERRATA E1: z = p_cmd - p_ideal + p_F, u = k . [x_dis, xdot_dis, z].
// pdot_dis = u (5) is realised exactly: over the tick the ZMP command ramps from
// p_ideal + pd with slope pdot_ideal + u (sampled-data feedback with u held).
void ClosedLoop::feedback() {
  if (plan_version_ != now_.version) now_.ideal = plan_.at(now_.tq);  // a re-plan moved the ideal state
  for (int a = 0; a < 2; ++a) {
    const lipm::AxisState& id = now_.ideal.axis[a];
    const double xd = now_.x[a] - id.x, vd = now_.v[a] - id.v;
    now_.u[a] = 0;
    if (use_feedback_ && cfg_.limit_poles) {
      pd_[a] = control::limit_zmp(xd, vd, now_.omega) - now_.p_F(a);  // (10), ERRATA E2
    } else if (use_feedback_) {
      now_.u[a] = control::feedback_input(gains_, xd, vd, pd_[a] + now_.p_F(a));
    }
    now_.p_cmd[a] = id.p + pd_[a];
    tk_.x_dis[a] = xd;
    tk_.xdot_dis[a] = vd;
    tk_.z_dis[a] = pd_[a] + now_.p_F(a);
    pd_[a] += now_.u[a] * cfg_.dt;
  }
}

// --- actuate: the ZMP command over [t, t + dt): the ideal ZMP polynomial of the segment
// the tick lies in (by its midpoint: t = k dt may fall a rounding error short of a
// boundary, and a cubic extrapolated over a tick is off by ~a3 dt^3) plus the feedback
// offset ramping with u (5); held after the end of the walk.
void ClosedLoop::actuate(Plant& plant, double t, const Eigen::Vector3d& push) {
  ZmpCommand cmd;
  cmd.p = now_.p_cmd;
  cmd.p_F = {now_.p_F(0), now_.p_F(1)};
  cmd.held = !(t < plan_.t_end());
  if (!cmd.held) {
    const plan::Segment& seg = plan_.segments()[plan_.segment_at(std::min(t + 0.5 * cfg_.dt, plan_.t_end()))];
    for (int a = 0; a < 2; ++a) {
      lipm::Poly& zp = cmd.over_period[a];
      zp = lipm::shifted(seg.axis[a].zmp(), now_.tq - seg.t_start);
      zp.c[0] += pd_[a] - now_.u[a] * cfg_.dt;  // pd was already advanced by u dt
      zp.c[1] += now_.u[a];
    }
  }
  plant.advance(cmd, push);
  now_.p_real = Eigen::Vector2d(plant.truth().zmp[0], plant.truth().zmp[1]);
}

// --- log: the tick record and the peaks
void ClosedLoop::log(const Plant& plant, double t, double t_reported, const Eigen::Vector3d& push,
                     const TickSink& sink) {
  (void)plant;
  const plan::PlanState& id = now_.ideal;
  const plan::Segment& seg = plan_.segments()[id.segment];
  tk_.t = t_reported;
  tk_.phase = seg.spec.phase;
  tk_.step = seg.spec.step;
  tk_.push = push;
  tk_.target_step = -1;
  for (std::size_t s = 0; s < walk_.steps.size(); ++s)
    if (land_[s] > t) {
      tk_.target_step = int(s);
      tk_.target = {walk_.steps[s].position.x(), walk_.steps[s].position.y()};
      break;
    }
  for (int a = 0; a < 2; ++a) {
    tk_.ideal_x[a] = id.axis[a].x;
    tk_.ideal_v[a] = id.axis[a].v;
    tk_.ideal_p[a] = id.axis[a].p;
    tk_.p[a] = now_.p_real(a);
    tk_.p_cmd[a] = now_.p_cmd[a];
    tk_.p_meas[a] = now_.p_meas(a);
    tk_.p_dis[a] = now_.p_F(a);
    tk_.selector[a] = now_.sel[a].e;
    tk_.alpha[a] = now_.sel[a].alpha;
  }
  if (sink) sink(tk_);
  const double zmp_dev2 = sq(now_.p_real(0) - id.axis[0].p) + sq(now_.p_real(1) - id.axis[1].p);
  if (zmp_dev2 > peak_zmp_dev2_) peak_zmp_dev2_ = zmp_dev2, res_.peak_zmp_deviation = std::sqrt(zmp_dev2);
  const double track2 = sq(tk_.x_dis[0]) + sq(tk_.x_dis[1]);  // the estimate against the plan
  tracking_sum2_ += track2;
  res_.com_tracking_max = std::max(res_.com_tracking_max, std::sqrt(track2));
  if (polygon_.contains(now_.p_meas, 1e-9)) ++zmp_inside_;
}

// --- judge: a fall, from the plant and the ground truth at t
bool ClosedLoop::judge(const Plant& plant, double t, bool last_tick) {
  if (const auto why = plant.fallen()) {  // a physical fall the plant can tell
    res_.fall_time = t;
    res_.fall_reason = *why;
    return true;
  }
  const double cog_dev = std::sqrt(sq(tk_.x[0] - now_.ideal.axis[0].x) + sq(tk_.x[1] - now_.ideal.axis[1].x));
  res_.peak_cog_deviation = std::max(res_.peak_cog_deviation, cog_dev);
  if (cog_dev > cfg_.fall_distance) {
    res_.fall_time = t;
    res_.fall_reason = "cog-deviation";
    return true;
  }
  const bool after_last_landing = t >= land_.back() && land_.back() > -INFINITY;
  if (after_last_landing && !last_tick) {
    const Eigen::Vector2d xi(tk_.x[0] + tk_.v[0] / now_.omega, tk_.x[1] + tk_.v[1] / now_.omega);
    if (!polygon_.contains(xi, kCaptureTolerance)) {
      res_.fall_time = t;
      res_.fall_reason = "capture-point-outside-final-support";
      return true;
    }
  }
  return false;
}

// --- early stop (early_stop.h): the state at the start of tick `next` and the prediction
bool ClosedLoop::decided(const Plant& plant, std::size_t next, const RunOptions& options) {
  // quick refusals from this tick alone (each is implied by the prediction's first step):
  // still re-planning, saturated, or the feedback offset at its peak
  if (use_stepping_ && (now_.sel[0].alpha != 0 || now_.sel[1].alpha != 0)) return false;
  if (now_.p_real(0) != now_.p_cmd[0] || now_.p_real(1) != now_.p_cmd[1]) return false;
  const double zmp = std::hypot(pd_[0], pd_[1]) + kEarlyStopSlack;
  if (!(zmp * zmp < peak_zmp_dev2_)) return false;
  const Eigen::Vector3d y = lpf_.value();
  if (!(std::abs(y.z()) <= 1e-9)) return false;  // p_F linear in the horizontal force only
  const double t = double(next) * cfg_.dt;
  const plan::PlanState id = plan_.at(std::min(t, plan_.t_end()));
  RunSnapshot now;
  now.tick = next;
  const plan::Segment& seg = plan_.segments()[id.segment];
  // p_F of the next tick: the estimate decays by the LPF with no force to follow
  const Eigen::Vector3d base_ref(id.axis[0].x, id.axis[1].x, seg.spec.zmp_start.z() + seg.spec.height);
  const Eigen::Vector3d zmp_ref(id.axis[0].p, id.axis[1].p, seg.spec.zmp_start.z());
  const Eigen::Vector2d pf = control::zmp_disturbance(base_ref, zmp_ref, (1.0 - lpf_.gain()) * y, mass_, gravity_);
  for (int a = 0; a < 2; ++a)
    now.dev[a] = {plant.truth().x[a] - id.axis[a].x, plant.truth().v[a] - id.axis[a].v, pd_[a], pf(a)};
  now.peak_zmp_dev2 = peak_zmp_dev2_;
  now.peak_cog = res_.peak_cog_deviation;
  now.fall_distance = cfg_.fall_distance;
  now.stepping = use_stepping_;
  if (!(std::hypot(now.dev[0].x, now.dev[1].x) + kEarlyStopSlack < std::min(now.fall_distance, now.peak_cog)))
    return false;
  // the margins of the current plan: walk0's, shared by a sweep, or streamed along the
  // prediction (they refer to walk_ and plan_, which stay as they are meanwhile)
  if (plan_version_ == 1 && options.margins) return decided_recovered(deviation_, *options.margins, now);
  const DecisionMargins margins(walk_, plan_, robot_, cfg_.dt, n_ticks_, next, false);
  return decided_recovered(deviation_, margins, now);
}

SimResult simulate(const plan::Footsteps& walk, const robot::Robot& robot, const std::optional<SimPush>& push,
                   const SimConfig& cfg, const TickSink& sink, const RunOptions& options) {
  ClosedLoop loop(walk, robot, cfg);
  LipmPlant plant(robot, cfg.dt, cfg.sensors);
  return loop.run(plant, push, sink, options);
}

}  // namespace gaitkit::sim
