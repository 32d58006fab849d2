#include "gaitkit/sim/feasibility.h"

#include "gaitkit/io/json.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gaitkit/io/error.h"
#include "gaitkit/io/text.h"
#include "gaitkit/io/time_grid.h"
#include "gaitkit/io/warning.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/sim/contact.h"

namespace gaitkit::sim {

FeasibilityOptions feasibility_options(const robot::Robot* robot, const std::string& robot_file,
                                       std::optional<double> max_step) {
  FeasibilityOptions o;
  o.robot = robot;
  o.robot_source = io::source_name(robot_file);
  o.max_step = max_step;
  return o;
}

const robot::Robot& default_sole_robot() {
  static const robot::Robot r = robot::robot_from_document(io::parse_document(
      R"({"schema": "gaitkit.robot/1", "name": "default sole", "mass": 1, "com_height": 0.8,
          "sole": {"length": )" + io::format_number(kDefaultSoleLength) + R"(, "width": )" +
          io::format_number(kDefaultSoleWidth) + "}}",
      "<default sole>", "robot"));
  return r;
}

const char* to_string(ViolationKind k) {
  switch (k) {
    case ViolationKind::ZmpOutsideSupport: return "zmp-outside-support";
    case ViolationKind::Crossing: return "crossing";
    case ViolationKind::Overlap: return "overlap";
    case ViolationKind::StepLimit: return "step-limit";
    default: return "reach";
  }
}

namespace {

std::string num3(double v) {  // lengths in messages: 3 decimals (mm)
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}
std::string mm(double m) { return num3(m) + " m"; }


std::string steps_text(const std::vector<int>& feet) {
  if (feet.size() == 1) return "step " + std::to_string(feet[0]);
  return "steps " + std::to_string(feet[0]) + " and " + std::to_string(feet[1]);
}

// The ZMP of every segment against the support of the feet on the ground.
void check_zmp(const plan::Footsteps& walk, const plan::Plan& plan, const robot::Robot& rob, const FeasibilityOptions& opt,
               std::vector<Violation>& out) {
  const io::TimeGrid grid(opt.sample_period);
  const auto& segs = plan.segments();
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const plan::Segment& s = segs[i];
    const std::vector<int> feet = feet_in_contact(s, i, walk.steps.size());
    bool known = true;
    for (int k : feet) known = known && k >= 0 && k < int(walk.steps.size());
    if (!known) continue;
    const Polygon support = support_polygon(rob, walk, feet);
    // samples on the global grid k h within the segment, and both of its ends
    const auto k0 = std::int64_t(std::ceil(s.t_start / opt.sample_period - 1e-9));
    const auto k1 = std::int64_t(std::floor(s.t_end() / opt.sample_period + 1e-9));
    std::optional<Violation> v;
    auto sample = [&](double t) {
      const double tau = std::clamp(t - s.t_start, 0.0, s.spec.duration);
      const Eigen::Vector2d p(s.axis[0].zmp()(tau), s.axis[1].zmp()(tau));
      const double d = support.signed_distance(p);
      if (d > opt.tolerance) {
        if (!v) {
          v = Violation{};
          v->kind = ViolationKind::ZmpOutsideSupport;
          v->steps = feet;
          v->phase = s.spec.phase;
          v->t_start = t;
        }
        v->t_end = t;
        if (d > v->amount) v->amount = d, v->t_worst = t, v->zmp = p;
      } else if (v) {
        out.push_back(*v);
        v.reset();
      }
    };
    sample(s.t_start);
    for (std::int64_t k = k0; k <= k1; ++k) {
      const double t = grid.at(k);
      if (t > s.t_start && t < s.t_end()) sample(t);
    }
    sample(s.t_end());
    if (v) out.push_back(*v);
  }
}

}  // namespace

Feasibility check_feasibility(const plan::Footsteps& walk, const plan::Plan* plan, const FeasibilityOptions& opt) {
  const robot::Robot& rob = opt.robot ? *opt.robot : default_sole_robot();
  Feasibility f;
  f.max_step = opt.max_step ? opt.max_step : opt.robot ? opt.robot->max_step : std::nullopt;
  const react::StepLimits limits = react::step_limits(rob);
  f.min_step_width = limits.min_width;
  f.max_step_width = limits.max_width;
  f.max_step_length = limits.max_length;
  const std::string pre = opt.context.empty() ? "" : opt.context + ": ";
  std::vector<Violation>& out = f.violations;
  if (plan) {
    f.soles = opt.robot ? "the soles of " + (opt.robot_source.empty() ? std::string("the robot") : opt.robot_source)
                        : "the default sole " + io::format_number(kDefaultSoleLength) + " x " +
                              io::format_number(kDefaultSoleWidth) + " m (no robot document)";
    const std::size_t first = out.size();
    check_zmp(walk, *plan, rob, opt, out);
    for (std::size_t i = first; i < out.size(); ++i) {
      Violation& v = out[i];
      const io::TimeGrid g(opt.sample_period);
      auto t = [&](double x) { return io::format_number(g.index(x) ? g.at(*g.index(x)) : x); };
      v.message = pre + "the ZMP leaves the support polygon (" + plan::to_string(v.phase) + " on " + steps_text(v.steps) +
                  ") from t = " + t(v.t_start) + " to " + t(v.t_end) + " s, by up to " + mm(v.amount) + " (at t = " +
                  t(v.t_worst) + " s, ZMP (" + num3(v.zmp.x()) + ", " + num3(v.zmp.y()) + "))";
    }
  }
  for (std::size_t i = 1; i < walk.steps.size(); ++i) {
    const plan::Step &a = walk.steps[i - 1], &b = walk.steps[i];
    const std::vector<int> pair{int(i) - 1, int(i)};
    const Eigen::Vector2d local = Eigen::Rotation2Dd(-a.yaw) * (b.position - a.position).head<2>();
    const auto step_limit = [&](const char* limit, double value, double bound, const std::string& what) {
      Violation v;
      v.kind = ViolationKind::StepLimit;
      v.steps = pair;
      v.amount = value;
      v.limit = limit;
      v.limit_value = bound;
      v.message = pre + "step " + std::to_string(i) + " lands " + mm(value) + " " + what + " step " + std::to_string(i - 1) +
                  ", " + (value < bound ? "closer than " : "beyond ") + limit + " = " + mm(bound);
      out.push_back(v);
    };
    if (f.max_step_length && std::abs(local.x()) > *f.max_step_length + opt.tolerance)
      step_limit("max_step_length", std::abs(local.x()), *f.max_step_length, local.x() > 0 ? "ahead of" : "behind");
    // crossing: b seen from a's frame; a left foot belongs at +y of a right one
    if (a.side != plan::Side::Unspecified && b.side != plan::Side::Unspecified && a.side != b.side) {
      const double wrong = b.side == plan::Side::Left ? -local.y() : local.y();
      if (wrong < 0 && -wrong < f.min_step_width - opt.tolerance)
        step_limit("min_step_width", -wrong, f.min_step_width, "beside");
      if (f.max_step_width && -wrong > *f.max_step_width + opt.tolerance)
        step_limit("max_step_width", -wrong, *f.max_step_width, "beside");
      if (wrong >= 0) {
        Violation v;
        v.kind = ViolationKind::Crossing;
        v.steps = pair;
        v.amount = wrong;
        v.message = pre + "steps " + std::to_string(i - 1) + " and " + std::to_string(i) + " cross: the " +
                    plan::to_string(b.side) + " foot (step " + std::to_string(i) + ") is " + mm(wrong) + " to the " +
                    (b.side == plan::Side::Left ? "right" : "left") + " of the " + plan::to_string(a.side) +
                    " foot (step " + std::to_string(i - 1) + "), in its frame";
        out.push_back(v);
      }
    }
    const double depth = sole_polygon(rob, a).overlap_depth(sole_polygon(rob, b));
    if (depth > opt.tolerance) {
      Violation v;
      v.kind = ViolationKind::Overlap;
      v.steps = pair;
      v.amount = depth;
      v.message = pre + "the soles of steps " + std::to_string(i - 1) + " and " + std::to_string(i) + " overlap by " + mm(depth);
      out.push_back(v);
    }
    const double length = (b.position - a.position).head<2>().norm();
    if (f.max_step && length > *f.max_step + opt.tolerance) {
      Violation v;
      v.kind = ViolationKind::Reach;
      v.steps = pair;
      v.amount = length;
      v.message = pre + "step " + std::to_string(i) + " lands " + mm(length) + " from step " + std::to_string(i - 1) +
                  ", beyond the reach of " + mm(*f.max_step);
      out.push_back(v);
    }
  }
  return f;
}

io::Json feasibility_to_json(const Feasibility& f) {
  io::Json vs = io::Json::array();
  for (const Violation& v : f.violations) {
    io::Json j = {{"kind", to_string(v.kind)}, {"steps", v.steps}};
    switch (v.kind) {
      case ViolationKind::ZmpOutsideSupport:
        j["phase"] = plan::to_string(v.phase);
        j["t_start_s"] = v.t_start;
        j["t_end_s"] = v.t_end;
        j["worst_t_s"] = v.t_worst;
        j["distance_m"] = v.amount;
        j["zmp_m"] = {v.zmp.x(), v.zmp.y()};
        break;
      case ViolationKind::Crossing: j["wrong_side_m"] = v.amount; break;
      case ViolationKind::Overlap: j["depth_m"] = v.amount; break;
      case ViolationKind::Reach:
        j["length_m"] = v.amount;
        j["max_step_m"] = *f.max_step;
        break;
      case ViolationKind::StepLimit:
        j["limit"] = v.limit;
        j["value_m"] = v.amount;
        j["limit_m"] = v.limit_value;
        break;
    }
    j["message"] = v.message;
    vs.push_back(j);
  }
  return {{"feasible", f.feasible()},
          {"checked",
           {{"zmp_support", f.soles.empty() ? io::Json(nullptr) : io::Json(f.soles)},
            {"crossing", true},
            {"overlap", true},
            {"max_step_m", f.max_step ? io::Json(*f.max_step) : io::Json(nullptr)},
            {"min_step_width_m", f.min_step_width},
            {"max_step_width_m", f.max_step_width ? io::Json(*f.max_step_width) : io::Json(nullptr)},
            {"max_step_length_m", f.max_step_length ? io::Json(*f.max_step_length) : io::Json(nullptr)}}},
          {"violations", vs}};
}

void report_feasibility(const Feasibility& f, bool strict) {
  if (f.feasible()) return;
  const std::size_t n = f.violations.size();
  if (strict)
    throw InfeasibleError(f.violations.front().message +
                          (n > 1 ? " (and " + std::to_string(n - 1) + " more violation" + (n > 2 ? "s" : "") + ")" : ""));
  constexpr std::size_t kShown = 5;
  for (std::size_t i = 0; i < std::min(n, kShown); ++i) io::warn("infeasible: " + f.violations[i].message);
  if (n > kShown) io::warn("infeasible: " + std::to_string(n - kShown) + " more violations (see the feasibility block)");
}

io::Json checked_feasibility(const plan::Footsteps& walk, const plan::Plan* plan, const FeasibilityOptions& opt,
                             bool strict) {
  const Feasibility f = check_feasibility(walk, plan, opt);
  report_feasibility(f, strict);
  return feasibility_to_json(f);
}

}  // namespace gaitkit::sim
