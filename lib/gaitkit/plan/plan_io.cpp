#include "gaitkit/plan/plan_io.h"

#include <cmath>
#include <limits>

#include "gaitkit/io/csv.h"
#include "gaitkit/plan/sampler.h"

namespace gaitkit::plan {

namespace {
const char* kAxis[2] = {"x", "y"};
}

io::Json plan_to_json(const Plan& plan, const Footsteps* footsteps, const io::Json& footsteps_extra) {
  io::Json segs = io::Json::array();
  for (const Segment& s : plan.segments()) {
    io::Json js = {{"t_start", s.t_start},
                   {"duration", s.spec.duration},
                   {"phase", to_string(s.spec.phase)},
                   {"step", s.spec.step >= 0 ? io::Json(s.spec.step) : io::Json(nullptr)},
                   {"height", s.spec.height},
                   {"omega", s.spec.omega},
                   {"com_z", {s.spec.com_z_start, s.spec.com_z_end}},
                   {"zmp_z", {s.spec.zmp_start.z(), s.spec.zmp_end.z()}}};
    for (int a = 0; a < 2; ++a) {
      const lipm::AxisSegment& ax = s.axis[a];
      const lipm::AxisState x0 = ax.at(0);
      js["axes"][kAxis[a]] = {{"zmp", ax.zmp().c}, {"V", ax.V()}, {"W", ax.W()}, {"com", {x0.x, x0.v}}};
    }
    segs.push_back(js);
  }
  const PlanState term = plan.terminal();
  io::Json j = {{"schema", "gaitkit.plan/1"},
                {"gravity", plan.gravity()},
                {"start_phase", to_string(plan.start_phase())},
                {"t_end", plan.t_end()},
                {"segments", segs},
                {"terminal",
                 {{"x", {term.axis[0].x, term.axis[0].v}}, {"y", {term.axis[1].x, term.axis[1].v}}}}};
  if (footsteps) j["footsteps"] = footsteps_to_json(*footsteps, footsteps_extra);
  return j;
}

Plan plan_from_document(const io::Document& doc) {
  const io::Node root(doc);
  const double g = root["gravity"].number();
  const std::string sp = root["start_phase"].string();
  const StartPhase start = sp == "single" ? StartPhase::Single : sp == "double" ? StartPhase::Double : StartPhase::Rest;
  const io::Node segs = root["segments"];
  std::vector<Segment> out;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const io::Node js = segs[i];
    Segment s;
    s.t_start = js["t_start"].number();
    s.spec.duration = js["duration"].number();
    if (!(s.spec.duration > 0)) js["duration"].fail("expected a positive duration");
    const std::string ph = js["phase"].string();
    s.spec.phase = ph == "SS" ? Phase::SS : ph == "DS" ? Phase::DS : Phase::Rest;
    if (js["step"].is_null()) {
      s.spec.step = -1;
    } else {  // the schema says a non-negative integer; it must also fit the int it is read into
      const double k = js["step"].number();
      if (!(k >= 0 && k <= std::numeric_limits<int>::max())) js["step"].fail("expected a step index (0 to 2147483647)");
      s.spec.step = int(k);
    }
    s.spec.height = js["height"].number();
    s.spec.omega = js["omega"].number();
    if (!(s.spec.omega > 0)) js["omega"].fail("expected a positive number");
    s.spec.com_z_start = js["com_z"][0].number();
    s.spec.com_z_end = js["com_z"][1].number();
    s.spec.zmp_start.z() = js["zmp_z"][0].number();
    s.spec.zmp_end.z() = js["zmp_z"][1].number();
    if (i > 0 && std::abs(s.t_start - out.back().t_end()) > 1e-9 * std::max(1.0, std::abs(s.t_start)))
      js["t_start"].fail("segment does not start where the previous one ends");
    for (int a = 0; a < 2; ++a) {
      const io::Node ax = js["axes"][kAxis[a]];
      lipm::Poly p;
      for (int k = 0; k < lipm::Poly::kSize; ++k) p.c[k] = ax["zmp"][k].number();
      const double V = ax["V"].number(), W = ax["W"].number();
      const double w = s.spec.omega, T = s.spec.duration;
      const double alpha = 0.5 * (V + W) * std::exp(w * T), beta = 0.5 * (V - W);
      s.spec.zmp[a] = p;
      s.axis[a] = lipm::AxisSegment(p, w, T, alpha, beta);
      s.spec.zmp_start(a) = p(0);
      s.spec.zmp_end(a) = p(T);
    }
    out.push_back(std::move(s));
  }
  return Plan(std::move(out), g, start);
}

void write_trajectory_csv(const SampleSource& next, double dt, io::OutputFile& out) {
  const io::TimeGrid grid(dt);
  io::CsvWriter csv(out, kTrajectoryHeader);
  PlanState s;
  while (next(s)) {
    csv.time(grid, s.t).text(to_string(s.phase));
    csv.num(s.axis[0].x).num(s.axis[1].x).num(s.com_z);
    csv.num(s.axis[0].v).num(s.axis[1].v);
    csv.num(s.axis[0].a).num(s.axis[1].a);
    csv.num(s.axis[0].p).num(s.axis[1].p);
    csv.end_row();
  }
  csv.flush();
}

void write_trajectory_csv(const Plan& plan, double dt, io::OutputFile& out) {
  Sampler sampler(plan, dt);
  write_trajectory_csv([&](PlanState& s) { return sampler.next(s); }, dt, out);
}

}  // namespace gaitkit::plan
