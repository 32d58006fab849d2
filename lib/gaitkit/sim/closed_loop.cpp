#include "gaitkit/sim/closed_loop.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "gaitkit/control/disturbance.h"
#include "gaitkit/control/estimator.h"
#include "gaitkit/lipm/segment.h"
#include "gaitkit/io/error.h"
#include "gaitkit/react/push_reaction.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/sim/support.h"

namespace gaitkit::sim {

const char* to_string(Strategy s) {
  switch (s) {
    case Strategy::Combined: return "combined";
    case Strategy::Feedback: return "feedback";
    case Strategy::Step: return "step";
    default: return "none";
  }
}

Strategy strategy_from_string(const std::string& s) {
  if (s == "combined") return Strategy::Combined;
  if (s == "feedback") return Strategy::Feedback;
  if (s == "step") return Strategy::Step;
  if (s == "none") return Strategy::None;
  throw InputError("--strategy: expected combined, feedback, step or none, got '" + s + "'");
}

namespace {

const robot::Foot& foot_of(const robot::Robot& r, const plan::Step& s) {
  return r.foot(s.side == plan::Side::Left ? robot::Side::Left : robot::Side::Right);
}

Polygon sole_polygon(const robot::Robot& r, const plan::Step& s) {
  const robot::Foot& f = foot_of(r, s);
  return Polygon::rectangle(s.position.head<2>(), s.yaw, f.bounds_x[0], f.bounds_x[1], f.bounds_y[0], f.bounds_y[1]);
}

// The feet on the ground in segment `seg` of a rest walk: SS the stance foot; DS the
// previous and the landing foot; rest the two initial or the two final feet.
std::vector<int> contacts(const plan::Segment& seg, std::size_t index, std::size_t count, std::size_t n_steps) {
  switch (seg.spec.phase) {
    case plan::Phase::SS: return {seg.spec.step};
    case plan::Phase::DS: return {seg.spec.step - 1, seg.spec.step};
    default: return index == 0 ? std::vector<int>{0, 1} : std::vector<int>{int(n_steps) - 2, int(n_steps) - 1};
  }
  (void)count;
}

Polygon support_polygon(const robot::Robot& r, const plan::Footsteps& walk, const std::vector<int>& feet) {
  std::vector<Eigen::Vector2d> pts;
  for (int k : feet) {
    const Polygon sole = sole_polygon(r, walk.steps[k]);
    for (const auto& v : sole.vertices()) pts.push_back(v);
  }
  return Polygon::hull(pts);
}

// Landing time of each step: start of the DS onto it (-inf for the two initial feet).
std::vector<double> landing_times(const plan::Plan& p, std::size_t n_steps) {
  std::vector<double> t(n_steps, -INFINITY);
  for (const auto& s : p.segments())
    if (s.spec.phase == plan::Phase::DS && s.spec.step >= 0 && t[s.spec.step] == -INFINITY) t[s.spec.step] = s.t_start;
  return t;
}

}  // namespace

SimResult simulate(const plan::Footsteps& walk0, const robot::Robot& robot, const std::optional<SimPush>& push,
                   const SimConfig& cfg, const TickSink& sink) {
  if (walk0.phase != plan::StartPhase::Rest)
    io::fail(walk0.source, io::Json::json_pointer("/start/phase"), "gait-sim needs a \"rest\" walk");
  if (!(cfg.dt > 0)) throw InputError("--dt: expected a positive control period");
  if (!(robot.mass > 0)) throw InputError("robot: mass must be positive");
  plan::Footsteps walk = walk0;
  plan::Plan plan = plan::plan_analytic(walk);
  // dt must divide the phases (the controller switches contacts on ticks)
  for (const auto& s : plan.segments()) {
    const double r = s.spec.duration / cfg.dt;
    if (std::abs(r - std::round(r)) > 1e-6)
      throw InputError("--dt " + std::to_string(cfg.dt) + ": does not divide the " + plan::to_string(s.spec.phase) +
                       " phase of " + std::to_string(s.spec.duration) + " s");
  }
  const double M = robot.mass, g = walk.gravity;
  const double w_nominal = plan.segments().front().spec.omega;
  SimResult res;
  res.poles = cfg.poles ? *cfg.poles : control::Poles{-0.5, -w_nominal, -20.0};
  // limit poles {0, -w, -inf} (10): applied as the ZMP law itself, p_dis = x0 + v0/w
  // Sampled-data gains realising the poles exactly at this control period; (9) as dt -> 0.
  const control::FeedbackGains K = control::sampled_gains_for_poles(
      cfg.limit_poles ? control::Poles{-1e-3, -w_nominal, -1e3} : res.poles, w_nominal, cfg.dt);  // ERRATA E1
  if (cfg.limit_poles) res.poles = {0.0, -w_nominal, -INFINITY};
  const bool use_feedback = cfg.strategy != Strategy::None;
  const bool use_stepping = cfg.strategy == Strategy::Combined || cfg.strategy == Strategy::Step;

  // sensors
  Channel<3> f_r(cfg.sensors.force, cfg.dt, cfg.sensors.seed * 7 + 1), f_l(cfg.sensors.force, cfg.dt, cfg.sensors.seed * 7 + 2);
  Channel<3> t_r(cfg.sensors.torque, cfg.dt, cfg.sensors.seed * 7 + 3), t_l(cfg.sensors.torque, cfg.dt, cfg.sensors.seed * 7 + 4);
  Channel<3> imu(cfg.sensors.imu, cfg.dt, cfg.sensors.seed * 7 + 5);
  control::LowPass lpf(cfg.lpf_cutoff, cfg.dt);  // (25), ERRATA E10
  const robot::FtSensor* ft_r = robot.ft_sensor(robot::Side::Right);
  const robot::FtSensor* ft_l = robot.ft_sensor(robot::Side::Left);
  const double d_r = ft_r ? ft_r->height : robot.foot(robot::Side::Right).ankle_height();
  const double d_l = ft_l ? ft_l->height : robot.foot(robot::Side::Left).ankle_height();

  react::PushReactionOptions ropt;
  ropt.window = cfg.window;
  ropt.mass = M;
  ropt.placement.max_deviation = cfg.max_deviation;
  for (const auto& st : walk0.steps) ropt.reach_reference.push_back(st.position.head<2>());

  std::array<double, 2> x{}, v{}, pd{}, p_real{};
  {
    const auto s0 = plan.at(0);
    for (int a = 0; a < 2; ++a) x[a] = s0.axis[a].x, v[a] = s0.axis[a].v, p_real[a] = s0.axis[a].p;
  }
  std::vector<double> land = landing_times(plan, walk.steps.size());
  const double t_final = plan.t_end() + cfg.settle;
  const std::size_t n_ticks = std::size_t(std::llround(t_final / cfg.dt)) + 1;
  double last_replan = -INFINITY;
  std::vector<int> feet;
  Polygon poly;
  std::size_t poly_segment = std::size_t(-1), poly_version = 0, plan_version = 1;
  Tick tk;
  lipm::ExactStep step;
  double peak_zmp_dev2 = 0;
  auto sq = [](double d) { return d * d; };
  for (std::size_t k = 0; k < n_ticks; ++k) {
    const double t = double(k) * cfg.dt;
    const double tq = std::min(t, plan.t_end());
    const plan::PlanState ideal = plan.at(tq);
    const plan::Segment& seg = plan.segments()[ideal.segment];  // valid until a re-plan below
    const double w = seg.spec.omega;
    // the support polygon changes only with the segment or a re-plan
    if (ideal.segment != poly_segment || plan_version != poly_version) {
      feet = contacts(seg, ideal.segment, plan.segments().size(), walk.steps.size());
      poly = support_polygon(robot, walk, feet);
      poly_segment = ideal.segment;
      poly_version = plan_version;
    }
    const Eigen::Vector3d F = push ? push->force(t) : Eigen::Vector3d::Zero();

    // --- sensors (state at t, ZMP applied over the last period)
    std::array<double, 2> acc{};
    for (int a = 0; a < 2; ++a) acc[a] = w * w * (x[a] - p_real[a]) + F(a) / M;
    const Eigen::Vector3d ground(M * w * w * (x[0] - p_real[0]), M * w * w * (x[1] - p_real[1]), M * g);
    // split between the feet: the ZMP is a convex combination of the foot origins
    std::array<double, 2> share{0, 0};  // right, left
    std::array<Eigen::Vector3d, 2> cop, sensor_pos;
    const Eigen::Vector2d p2(p_real[0], p_real[1]);
    std::array<const plan::Step*, 2> on{nullptr, nullptr};
    for (int kf : feet) on[walk.steps[kf].side == plan::Side::Left ? 1 : 0] = &walk.steps[kf];
    if (on[0] && on[1]) {
      const Eigen::Vector2d o0 = on[0]->position.head<2>(), o1 = on[1]->position.head<2>();
      const double l2 = (o1 - o0).squaredNorm();
      const double lam = l2 > 0 ? std::clamp((p2 - o0).dot(o1 - o0) / l2, 0.0, 1.0) : 0.5;
      share = {1 - lam, lam};
    } else {
      share = {on[0] ? 1.0 : 0.0, on[1] ? 1.0 : 0.0};
    }
    for (int sd = 0; sd < 2; ++sd) {
      const plan::Step* st = on[sd] ? on[sd] : (sd == 0 ? &walk.steps[1] : &walk.steps[0]);
      const Eigen::Vector2d base = st->position.head<2>();
      const Eigen::Vector2d off = on[0] && on[1] ? Eigen::Vector2d(p2 - ((share[0] * on[0]->position.head<2>()) +
                                                                       (share[1] * on[1]->position.head<2>())))
                                                : Eigen::Vector2d(p2 - base);
      cop[sd] = Eigen::Vector3d(base.x() + off.x(), base.y() + off.y(), st->position.z());
      sensor_pos[sd] = Eigen::Vector3d(base.x(), base.y(), st->position.z() + (sd == 0 ? d_r : d_l));
    }
    const Wrench wr_true = wrench_at_sensor(share[0] * ground, cop[0], sensor_pos[0]);
    const Wrench wl_true = wrench_at_sensor(share[1] * ground, cop[1], sensor_pos[1]);
    tk.right.force = f_r.measure(wr_true.force);
    tk.right.torque = t_r.measure(wr_true.torque);
    tk.left.force = f_l.measure(wl_true.force);
    tk.left.torque = t_l.measure(wl_true.torque);
    tk.imu = imu.measure(Eigen::Vector3d(acc[0], acc[1], 0.0));
    Eigen::Vector2d pm = p2;
    measured_zmp(tk.right, sensor_pos[0], tk.left, sensor_pos[1], seg.spec.zmp_start.z(), pm,
                 {on[0] != nullptr, on[1] != nullptr});  // contacts of the current phase

    // --- estimator (24)-(25), ERRATA E10; ZMP disturbance (26)-(27), ERRATA E11
    tk.fext_raw = control::external_force(M, tk.imu, g, tk.right.force, tk.left.force);
    tk.fext = lpf.update(tk.fext_raw);
    const Eigen::Vector3d base_ref(ideal.axis[0].x, ideal.axis[1].x, seg.spec.zmp_start.z() + seg.spec.height);
    const Eigen::Vector3d zmp_ref(ideal.axis[0].p, ideal.axis[1].p, seg.spec.zmp_start.z());
    const Eigen::Vector2d p_F = control::zmp_disturbance(base_ref, zmp_ref, tk.fext, M, g);

    // --- selector (28), ERRATA E12, bounds of the support polygon about the ideal ZMP
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = Eigen::Vector2d::Constant(-INFINITY);
    for (const auto& vtx : poly.vertices()) lo = lo.cwiseMin(vtx), hi = hi.cwiseMax(vtx);
    std::array<control::Selection, 2> sel;
    std::array<Eigen::Vector2d, 2> dis;
    for (int a = 0; a < 2; ++a) {
      dis[a] = {x[a] - ideal.axis[a].x, v[a] - ideal.axis[a].v};
      sel[a] = control::select(dis[a](0), dis[a](1), p_F(a), w, std::min(0.0, lo(a) - ideal.axis[a].p),
                               std::max(0.0, hi(a) - ideal.axis[a].p));
      if (cfg.strategy == Strategy::Step && sel[a].side != 0) sel[a].alpha = 1.0;
    }

    // --- reactive step
    const std::size_t version_before = plan_version;
    const bool out = sel[0].alpha != 0 || sel[1].alpha != 0;
    if (use_stepping && out && t < plan.t_end() && seg.spec.phase != plan::Phase::Rest &&
        t - last_replan >= cfg.replan_period - 1e-12) {
      ropt.locked.clear();
      for (std::size_t s = 0; s < walk.steps.size(); ++s)
        if (land[s] - t < cfg.lock) ropt.locked.push_back(int(s));
      std::array<Eigen::Vector2d, 2> shift;
      for (int a = 0; a < 2; ++a)
        shift[a] = cfg.shift_selector ? Eigen::Vector2d(sel[a].alpha * (dis[a](0) - p_F(a)), sel[a].alpha * dis[a](1))
                                      : Eigen::Vector2d(sel[a].alpha * dis[a]);
      // Beyond the reach (--max-deviation) the step takes the largest feasible share of
      // the shift (bisection on its scale); the rest stays with the feedback.
      std::optional<react::PushReaction> r;
      double scale_used = 0;
      auto attempt = [&](double scale) {
        try {
          r = react::reactive_walk(walk, plan, t, {shift[0] * scale, shift[1] * scale}, ropt);
          r->t = t;
          scale_used = scale;
          return true;
        } catch (const NumericalError&) {
          return false;
        } catch (const InputError&) {
          return false;
        }
      };
      if (!attempt(1.0)) {
        double lo = 0, hi = 1;
        for (int it = 0; it < 8; ++it) {
          const double mid = 0.5 * (lo + hi);
          if (attempt(mid)) lo = mid; else hi = mid;
        }
        r.reset();
        if (lo > 0) attempt(lo);
      }
      last_replan = t;
      if (r) {
        try {
          react::replan_trajectory(*r, walk, plan, {shift[0] * scale_used, shift[1] * scale_used});
        } catch (const InputError&) {
          r.reset();
        } catch (const NumericalError&) {
          r.reset();
        }
      }
      if (r) {
        walk = r->walk;
        plan = r->trajectory;
        ++plan_version;
        land = landing_times(plan, walk.steps.size());
        ++res.replans;
      }
    }
    // after a re-plan the ideal state moved
    const plan::PlanState id2 = plan_version == version_before ? ideal : plan.at(tq);

    // --- feedback (6)-(9), ERRATA E1: z = p_cmd - p_ideal + p_F, u = k . [x_dis, xdot_dis, z].
    // pdot_dis = u (5) is realised exactly: over the tick the ZMP command ramps from
    // p_ideal + pd with slope pdot_ideal + u (sampled-data feedback with u held).
    std::array<double, 2> p_cmd{}, u{};
    for (int a = 0; a < 2; ++a) {
      const double xd = x[a] - id2.axis[a].x, vd = v[a] - id2.axis[a].v;
      if (use_feedback && cfg.limit_poles) {
        pd[a] = control::limit_zmp(xd, vd, w) - p_F(a);  // (10), ERRATA E2
      } else if (use_feedback) {
        u[a] = control::feedback_input(K, xd, vd, pd[a] + p_F(a));
      }
      p_cmd[a] = id2.axis[a].p + pd[a];
      tk.x_dis[a] = xd;
      tk.xdot_dis[a] = vd;
      tk.z_dis[a] = pd[a] + p_F(a);
      pd[a] += u[a] * cfg.dt;
    }
    const Eigen::Vector2d p_sat = poly.project(Eigen::Vector2d(p_cmd[0], p_cmd[1]));

    // --- log
    tk.t = t;
    // (`seg` refers into the plan before a re-plan of this tick: the current plan's segment)
    const plan::Segment& seg_now = plan.segments()[id2.segment];
    tk.phase = seg_now.spec.phase;
    tk.step = seg_now.spec.step;
    tk.push = F;
    tk.target_step = -1;
    for (std::size_t s = 0; s < walk.steps.size(); ++s)
      if (land[s] > t) {
        tk.target_step = int(s);
        tk.target = {walk.steps[s].position.x(), walk.steps[s].position.y()};
        break;
      }
    for (int a = 0; a < 2; ++a) {
      tk.ideal_x[a] = id2.axis[a].x;
      tk.ideal_v[a] = id2.axis[a].v;
      tk.ideal_p[a] = id2.axis[a].p;
      tk.x[a] = x[a];
      tk.v[a] = v[a];
      tk.a[a] = acc[a];
      tk.p[a] = p_sat(a);
      tk.p_cmd[a] = p_cmd[a];
      tk.p_meas[a] = pm(a);
      tk.p_dis[a] = p_F(a);
      tk.selector[a] = sel[a].e;
      tk.alpha[a] = sel[a].alpha;
    }
    if (sink) sink(tk);
    const double zmp_dev2 = sq(p_sat(0) - id2.axis[0].p) + sq(p_sat(1) - id2.axis[1].p);
    if (zmp_dev2 > peak_zmp_dev2) peak_zmp_dev2 = zmp_dev2, res.peak_zmp_deviation = std::sqrt(zmp_dev2);
    const double cog_dev = std::sqrt(sq(x[0] - id2.axis[0].x) + sq(x[1] - id2.axis[1].x));
    res.peak_cog_deviation = std::max(res.peak_cog_deviation, cog_dev);
    res.ticks = k + 1;

    // --- fall detection
    if (cog_dev > cfg.fall_distance) {
      res.fall_time = t;
      res.fall_reason = "cog-deviation";
      break;
    }
    const bool after_last_landing = t >= land.back() && land.back() > -INFINITY;
    if (after_last_landing && k + 1 < n_ticks) {
      const Eigen::Vector2d xi(x[0] + v[0] / w, x[1] + v[1] / w);
      if (!poly.contains(xi, 1e-9)) {
        res.fall_time = t;
        res.fall_reason = "capture-point-outside-final-support";
        break;
      }
    }

    // --- plant over [t, t + dt): exact. Unsaturated, the ZMP is the ideal ZMP polynomial
    // plus the feedback offset ramping with u (5); saturated, it is held. F_ext is held, i.e.
    // a constant shift -F/(M w^2) of the effective ZMP.
    // the segment the tick lies in (by its midpoint: t = k dt may fall a rounding error short
    // of a boundary, and a cubic extrapolated over a tick is off by ~a3 dt^3)
    const plan::Segment& seg2 = plan.segments()[plan.segment_at(std::min(t + 0.5 * cfg.dt, plan.t_end()))];
    for (int a = 0; a < 2; ++a) {
      p_real[a] = p_sat(a);
      lipm::Poly zp;
      const bool saturated = std::abs(p_sat(a) - p_cmd[a]) > 1e-12;
      if (!saturated && t < plan.t_end()) {
        zp = lipm::shifted(seg2.axis[a].zmp(), tq - seg2.t_start);
        zp.c[0] += pd[a] - u[a] * cfg.dt;  // pd was already advanced by u dt
        zp.c[1] += u[a];
      } else {
        zp.c[0] = p_sat(a);
      }
      zp.c[0] -= F(a) / (M * w * w);
      if (step.omega() != w) step = lipm::ExactStep(w, cfg.dt);  // (13) over one tick
      const lipm::AxisState e = step(zp, x[a], v[a]);
      x[a] = e.x;
      v[a] = e.v;
    }
  }
  res.final_walk = walk;
  if (!res.fall_time) {
    const Polygon final_poly = support_polygon(robot, walk, {int(walk.steps.size()) - 2, int(walk.steps.size()) - 1});
    res.recovered = std::hypot(v[0], v[1]) < 0.05 && final_poly.contains(Eigen::Vector2d(x[0], x[1]));
    if (!res.recovered) res.fall_reason = "not-at-rest-at-end";
  }
  for (std::size_t s = 0; s < walk.steps.size(); ++s) {
    const Eigen::Vector2d d = walk.steps[s].position.head<2>() - walk0.steps[s].position.head<2>();
    if (d.norm() > 0) res.modified_steps.push_back({int(s), d});
  }
  return res;
}

const char* const kLogHeader =
    "t_s,phase,step,ideal_com_x_m,ideal_com_y_m,ideal_com_vx_mps,ideal_com_vy_mps,ideal_zmp_x_m,ideal_zmp_y_m,"
    "com_x_m,com_y_m,com_vx_mps,com_vy_mps,com_ax_mps2,com_ay_mps2,zmp_x_m,zmp_y_m,zmp_cmd_x_m,zmp_cmd_y_m,"
    "zmp_meas_x_m,zmp_meas_y_m,rf_fx_n,rf_fy_n,rf_fz_n,rf_tx_nm,rf_ty_nm,rf_tz_nm,lf_fx_n,lf_fy_n,lf_fz_n,"
    "lf_tx_nm,lf_ty_nm,lf_tz_nm,imu_ax_mps2,imu_ay_mps2,imu_az_mps2,push_fx_n,push_fy_n,push_fz_n,"
    "fext_raw_x_n,fext_raw_y_n,fext_raw_z_n,fext_x_n,fext_y_n,fext_z_n,pdis_x_m,pdis_y_m,xdis_x_m,xdis_y_m,"
    "xdotdis_x_mps,xdotdis_y_mps,zdis_x_m,zdis_y_m,selector_x_m,selector_y_m,alpha_x,alpha_y,target_step,"
    "target_x_m,target_y_m";

void write_log_row(io::CsvWriter& w, const Tick& t) {
  auto pair = [&](const std::array<double, 2>& v) { w.num(v[0]).num(v[1]); };
  auto vec = [&](const Eigen::Vector3d& v) { w.num(v.x()).num(v.y()).num(v.z()); };
  w.num(t.t).text(plan::to_string(t.phase)).integer(t.step);
  pair(t.ideal_x), pair(t.ideal_v), pair(t.ideal_p), pair(t.x), pair(t.v), pair(t.a), pair(t.p), pair(t.p_cmd),
      pair(t.p_meas);
  vec(t.right.force), vec(t.right.torque), vec(t.left.force), vec(t.left.torque), vec(t.imu), vec(t.push);
  vec(t.fext_raw), vec(t.fext);
  pair(t.p_dis), pair(t.x_dis), pair(t.xdot_dis), pair(t.z_dis), pair(t.selector), pair(t.alpha);
  w.integer(t.target_step);
  pair(t.target);
  w.end_row();
}

namespace {
io::Json poles_json(const control::Poles& p) {
  io::Json j = io::Json::array();
  for (const auto& z : p)
    j.push_back(!std::isfinite(z.real()) ? io::Json("-inf")
                : z.imag() == 0           ? io::Json(z.real())
                                          : io::Json{{"re", z.real()}, {"im", z.imag()}});
  return j;
}
io::Json noise_json(const ChannelNoise& n) { return {{"std", n.std}, {"bias", n.bias}, {"delay_s", n.delay}}; }
}  // namespace

io::Json summary_to_json(const SimResult& r, const SimConfig& cfg, const robot::Robot& robot,
                         const std::optional<SimPush>& push) {
  io::Json mods = io::Json::array();
  for (const auto& m : r.modified_steps) mods.push_back({{"index", m.index}, {"delta", {m.delta.x(), m.delta.y()}}});
  return {{"schema", "gaitkit.simsummary/1"},
          {"recovered", r.recovered},
          {"fall_time_s", r.fall_time ? io::Json(*r.fall_time) : io::Json(nullptr)},
          {"fall_reason", r.fall_reason.empty() ? io::Json(nullptr) : io::Json(r.fall_reason)},
          {"peak_zmp_deviation_m", r.peak_zmp_deviation},
          {"peak_cog_deviation_m", r.peak_cog_deviation},
          {"modified_steps", mods},
          {"replans", r.replans},
          {"ticks", r.ticks},
          {"parameters",
           {{"poles", poles_json(r.poles)},
            {"limit_poles", cfg.limit_poles},
            {"lpf_cutoff_radps", cfg.lpf_cutoff},
            {"strategy", to_string(cfg.strategy)},
            {"seed", cfg.sensors.seed},
            {"dt_s", cfg.dt},
            {"lock_s", cfg.lock},
            {"window", cfg.window},
            {"max_deviation_m", cfg.max_deviation ? io::Json(*cfg.max_deviation) : io::Json(nullptr)},
            {"fall_distance_m", cfg.fall_distance},
            {"settle_s", cfg.settle},
            {"robot", robot.name},
            {"push", push ? sim_push_to_json(*push) : io::Json(nullptr)}}}};
}

io::Json log_meta_json(const plan::Footsteps& walk, const robot::Robot& robot, const std::optional<SimPush>& push,
                       const SimConfig& cfg, const SimResult& r) {
  return {{"schema", "gaitkit.simlog/1"},
          {"dt_s", cfg.dt},
          {"columns", kLogHeader},
          {"robot", robot::robot_to_json(robot)},
          {"walk", plan::footsteps_to_json(walk)},
          {"sensors",
           {{"force", noise_json(cfg.sensors.force)},
            {"torque", noise_json(cfg.sensors.torque)},
            {"imu", noise_json(cfg.sensors.imu)},
            {"seed", cfg.sensors.seed}}},
          {"controller",
           {{"poles", poles_json(r.poles)},
            {"lpf_cutoff_radps", cfg.lpf_cutoff},
            {"strategy", to_string(cfg.strategy)},
            {"lock_s", cfg.lock},
            {"window", cfg.window}}},
          {"push", push ? sim_push_to_json(*push) : io::Json(nullptr)}};
}

}  // namespace gaitkit::sim
