#include "gaitkit/react/push_reaction.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gaitkit/io/error.h"
#include "gaitkit/plan/layout.h"
#include "gaitkit/react/replan.h"

namespace gaitkit::react {

namespace {

Eigen::Vector3d vec3(const io::Node& n) { return {n[0].number(), n[1].number(), n[2].number()}; }

void check_not_at_rest(const plan::Plan& plan, double t) {
  if (plan.segments()[plan.segment_at(t)].spec.phase == plan::Phase::Rest)
    throw InputError("t = " + format_time(t) + " s is in a rest segment; a reactive step needs a walking phase");
}

}  // namespace

EstimatedPush estimated_push_from_document(const io::Document& doc, double t) {
  const io::Node root(doc);
  EstimatedPush p;
  if (root.has("force") == root.has("series")) root.fail("exactly one of \"force\" and \"series\" is required");
  if (root.has("force")) {
    p.force = vec3(root["force"]);
  } else {
    const io::Node s = root["series"];
    double t_prev = -INFINITY;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const double ti = s[i][0].number();
      if (!(ti > t_prev)) s[i][0].fail("series times must increase");
      t_prev = ti;
    }
    // linear interpolation, held constant outside the series
    std::size_t i = 0;
    while (i + 1 < s.size() && s[i + 1][0].number() <= t) ++i;
    const double t0 = s[i][0].number();
    Eigen::Vector3d f0(s[i][1].number(), s[i][2].number(), s[i][3].number());
    if (i + 1 < s.size() && t > t0) {
      const double t1 = s[i + 1][0].number();
      const Eigen::Vector3d f1(s[i + 1][1].number(), s[i + 1][2].number(), s[i + 1][3].number());
      f0 += (f1 - f0) * ((t - t0) / (t1 - t0));
    }
    p.force = f0;
  }
  if (!root.has("point")) root.fail("missing required field \"point\" (the base point where the force acts)");
  p.point = vec3(root["point"]);
  if (root.has("mass")) p.mass = root["mass"].number();
  if (root.has("disturbance")) {
    const io::Node d = root["disturbance"];
    const char* names[2] = {"x", "y"};
    for (int a = 0; a < 2; ++a)
      if (d.has(names[a])) p.disturbance[a] = {d[names[a]][0].number(), d[names[a]][1].number()};
  }
  if (root.has("support")) {
    const io::Node s = root["support"];
    std::array<std::array<double, 2>, 2> b{};
    const char* names[2] = {"x", "y"};
    for (int a = 0; a < 2; ++a) {
      const io::Node iv = s[names[a]];
      b[a] = {iv[0].number(), iv[1].number()};
      if (!(b[a][0] <= 0 && b[a][1] >= 0)) iv.fail("expected [lower, upper] with lower <= 0 <= upper (relative to the ZMP)");
    }
    p.support = b;
  }
  return p;
}

void check_walking_at(const plan::Plan& plan, double t) {
  check_inside_walk(plan, t);
  check_not_at_rest(plan, t);
}

plan::Footsteps cut_window(const plan::Footsteps& walk, const plan::Plan& plan, double t, const plan::ComState& x_at,
                           int n_free, std::vector<int>* window_steps) {
  check_not_at_rest(plan, t);
  const std::size_t j = plan.segment_at(t);
  const plan::Segment& seg = plan.segments()[j];
  const int k = seg.spec.step;
  const bool single = seg.spec.phase == plan::Phase::SS;
  const int first = single ? k : k - 1;
  const int last_available = int(walk.steps.size()) - 1;
  const int last = std::min(last_available, (single ? k : k) + n_free);
  plan::Footsteps w = walk;
  w.phase = single ? plan::StartPhase::Single : plan::StartPhase::Double;
  w.steps.assign(walk.steps.begin() + first, walk.steps.begin() + last + 1);
  w.timing.first = seg.t_end() - t;
  w.start_com = x_at;
  const plan::PlanState now = plan.at(t);
  w.start_zmp = Eigen::Vector2d(now.axis[0].p, now.axis[1].p);
  w.com_z.clear();
  w.com_height = seg.spec.height;  // the window uses the current segment's LIPM height
  // The walk's "qp" weights (one per free step of the walk) do not apply to the window.
  w.qp_weights.reset();
  if (window_steps) {
    window_steps->clear();
    for (int i = first; i <= last; ++i) window_steps->push_back(i);
  }
  return w;
}

PushReaction reactive_step(const plan::Footsteps& walk, const plan::Plan& plan, double t,
                           const std::array<Eigen::Vector2d, 2>& shift, const PushReactionOptions& opt) {
  PushReaction r = reactive_walk(walk, plan, t, shift, opt);
  replan_trajectory(r, walk, plan, shift);
  return r;
}

void replan_trajectory(PushReaction& r, const plan::Footsteps& walk, const plan::Plan& plan,
                       const std::array<Eigen::Vector2d, 2>& shift) {
  const plan::PlanState ideal = plan.at(r.t);
  plan::ComState disturbed;
  for (int a = 0; a < 2; ++a) disturbed[a] = Eigen::Vector2d(ideal.axis[a].x, ideal.axis[a].v) + shift[a];
  r.trajectory = splice(plan, r.t, replan_from(r.walk, walk, plan, r.t, disturbed));
}

PushReaction reactive_walk(const plan::Footsteps& walk, const plan::Plan& plan, double t,
                           const std::array<Eigen::Vector2d, 2>& shift, const PushReactionOptions& opt) {
  PushReaction r;
  r.t = t;
  const plan::PlanState ideal = plan.at(t);
  plan::ComState disturbed, undisturbed;
  for (int a = 0; a < 2; ++a) {
    undisturbed[a] = {ideal.axis[a].x, ideal.axis[a].v};
    disturbed[a] = undisturbed[a] + shift[a];  // x(T1) += alpha x_dis, xdot(T1) += alpha xdot_dis
  }
  r.walk = walk;
  r.deltas.assign(walk.steps.size(), Eigen::Vector2d::Zero());
  const std::array<bool, 2> moves{shift[0].norm() != 0, shift[1].norm() != 0};
  r.stepped = moves[0] || moves[1];
  if (r.stepped) {
    // Axes whose disturbance stays within the bounds go entirely to the feedback.
    PlacementOptions popt = opt.placement;
    for (int a = 0; a < 2; ++a) popt.axes[a] = popt.axes[a] && moves[a];
    PlacementOptions unbounded = popt;
    unbounded.max_deviation.reset();
    unbounded.use_document_bounds = false;
    unbounded.limits.reset();
    const plan::Footsteps win0 = cut_window(walk, plan, t, undisturbed, opt.window, &r.window_steps);
    const Placement base = place_footsteps(win0, unbounded);
    // Window consistent with the ideal state: its steps at the undisturbed solution; the
    // locked steps may not move from there.
    plan::Footsteps win = base.result;
    win.start_com = disturbed;
    // Bounds as window bounds: a walk step ends at walk + (moved - base), so |final - ref| <= d
    // is moved in [ref - d - walk + base, ref + d - walk + base]; locked steps stay at base.
    const std::optional<double> reach = popt.max_deviation;
    popt.max_deviation.reset();
    for (std::size_t i = 0; i < r.window_steps.size(); ++i) {
      plan::Step& st = win.steps[i];
      const int ws = r.window_steps[i];
      const bool locked = std::find(opt.locked.begin(), opt.locked.end(), ws) != opt.locked.end();
      for (int a = 0; a < 2; ++a) {
        if (locked) {
          st.bounds[a] = std::array<double, 2>{st.position(a), st.position(a)};
        } else if (reach) {
          const double ref = std::size_t(ws) < opt.reach_reference.size() ? opt.reach_reference[ws](a) : walk.steps[ws].position(a);
          const double off = st.position(a) - walk.steps[ws].position(a);
          st.bounds[a] = std::array<double, 2>{ref - *reach + off, ref + *reach + off};
        }
      }
    }
    popt.use_document_bounds = true;
    // the limits hold on the walk's steps: window step i ends at walk + (moved - base)
    popt.offsets.resize(r.window_steps.size());
    for (std::size_t i = 0; i < r.window_steps.size(); ++i)
      popt.offsets[i] = walk.steps[std::size_t(r.window_steps[i])].position.head<2>() - win.steps[i].position.head<2>();
    const Placement moved = place_footsteps(win, popt);
    const int nw = int(r.window_steps.size());
    const auto free = free_steps(win);
    Eigen::Vector2d last_delta = Eigen::Vector2d::Zero();
    for (int i : free) {
      for (int a = 0; a < 2; ++a)
        r.deltas[r.window_steps[i]](a) = moved.result.steps[i].position(a) - base.result.steps[i].position(a);
      last_delta = r.deltas[r.window_steps[i]];
    }
    for (int s = r.window_steps[nw - 1] + 1; s < int(walk.steps.size()); ++s) r.deltas[s] = last_delta;
    for (std::size_t s = 0; s < walk.steps.size(); ++s) r.walk.steps[s].position.head<2>() += r.deltas[s];
    r.placement = moved;
    r.window = win;
  }
  return r;
}

PushSelection select_push(const plan::Plan& plan, double t, const EstimatedPush& push, const PushReactionOptions& opt) {
  check_inside_walk(plan, t);
  const plan::PlanState ideal = plan.at(t);
  const plan::Segment& seg = plan.segments()[ideal.segment];
  const Eigen::Vector3d zmp(ideal.axis[0].p, ideal.axis[1].p, seg.spec.zmp_start.z());
  PushSelection s;
  s.p_dis = control::zmp_disturbance(push.point, zmp, push.force, opt.mass, plan.gravity());  // E11
  for (int a = 0; a < 2; ++a) {
    const Eigen::Vector2d& d = push.disturbance[a];
    s.selection[a] = control::select(d(0), d(1), s.p_dis(a), seg.spec.omega, opt.support[a][0], opt.support[a][1]);  // E12
    s.shift[a] = s.selection[a].alpha * d;
  }
  return s;
}

PushReaction react_to_push(const plan::Footsteps& walk, const plan::Plan& plan, double t, const EstimatedPush& push,
                           const PushReactionOptions& opt) {
  const PushSelection s = select_push(plan, t, push, opt);
  PushReaction r = reactive_step(walk, plan, t, s.shift, opt);
  r.p_dis = s.p_dis;
  r.selection = s.selection;
  return r;
}

std::array<std::array<double, 2>, 2> support_about_zmp(const robot::Robot& robot, const plan::Footsteps& walk,
                                                       const plan::Plan& plan, double t) {
  check_not_at_rest(plan, t);
  const plan::PlanState now = plan.at(t);
  const plan::Segment& seg = plan.segments()[now.segment];
  std::vector<int> feet{seg.spec.step};
  if (seg.spec.phase == plan::Phase::DS) feet.push_back(seg.spec.step - 1);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = Eigen::Vector2d::Constant(-INFINITY);
  for (int k : feet) {
    const plan::Step& st = walk.steps[k];
    const robot::Foot& foot = robot.foot(robot::side_of(st.side));
    const Eigen::Rotation2Dd R(st.yaw);
    for (double bx : foot.bounds_x)
      for (double by : foot.bounds_y) {
        const Eigen::Vector2d c = st.position.head<2>() + R * Eigen::Vector2d(bx, by);
        lo = lo.cwiseMin(c);
        hi = hi.cwiseMax(c);
      }
  }
  std::array<std::array<double, 2>, 2> b{};
  for (int a = 0; a < 2; ++a) {
    b[a] = {lo(a) - now.axis[a].p, hi(a) - now.axis[a].p};
    if (!(b[a][0] <= 0 && b[a][1] >= 0))
      throw InputError("the ideal ZMP at t = " + format_time(t) + " s is outside the support polygon of the robot's soles");
  }
  return b;
}

io::Json push_reaction_to_json(const PushReaction& r, const plan::Footsteps& reference) {
  const char* names[2] = {"x", "y"};
  io::Json j = {{"t", r.t}, {"p_dis", {r.p_dis(0), r.p_dis(1)}}, {"stepped", r.stepped},
                {"capture_point_shift_convention", "alpha (x_dis + xdot_dis / omega) (ERRATA E12)"}};
  for (int a = 0; a < 2; ++a) {
    const auto& s = r.selection[a];
    j["axes"][names[a]] = {{"selector", s.e},
                           {"alpha", s.alpha},
                           {"bound", s.side == 0 ? io::Json(nullptr) : io::Json(s.side > 0 ? "upper" : "lower")},
                           {"feedback_share", s.feedback_share()},
                           {"step_share", s.alpha * s.e}};
  }
  io::Json steps = io::Json::array();
  for (std::size_t i = 0; i < r.deltas.size(); ++i)
    if (r.deltas[i].norm() > 0)
      steps.push_back({{"index", i},
                       {"reference", {reference.steps[i].position.x(), reference.steps[i].position.y()}},
                       {"position", {r.walk.steps[i].position.x(), r.walk.steps[i].position.y()}},
                       {"delta", {r.deltas[i](0), r.deltas[i](1)}}});
  j["modified_steps"] = steps;
  // the share of the shift the reactive step took (< 1: the bounds or the step limits left
  // no placement for all of it; 0 with stepped false: none at all, the feedback keeps it)
  j["step_share"] = r.share;
  j["window_steps"] = r.window_steps;
  if (r.placement) j["window_qp"] = placement_to_json(*r.placement, r.window);
  if (r.timing)
    j["timing"] = {{"step", r.timing->step},
                   {"changed", r.timing->changed},
                   {"remaining_single_support_before_s", r.timing->remaining_before},
                   {"remaining_single_support_s", r.timing->remaining},
                   {"single_support_before_s", r.timing->single_support_before},
                   {"single_support_s", r.timing->single_support}};
  return j;
}

}  // namespace gaitkit::react
