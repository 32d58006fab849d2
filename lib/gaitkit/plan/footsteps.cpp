#include "gaitkit/plan/footsteps.h"

#include <Eigen/Geometry>
#include <cmath>

#include "gaitkit/io/plausible.h"

namespace gaitkit::plan {

const char* to_string(Side s) {
  switch (s) {
    case Side::Left: return "left";
    case Side::Right: return "right";
    default: return "unspecified";
  }
}

const char* to_string(StartPhase p) {
  switch (p) {
    case StartPhase::Single: return "single";
    case StartPhase::Double: return "double";
    default: return "rest";
  }
}

Eigen::Matrix3d yaw_rotation(double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Eigen::Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

std::size_t min_steps(StartPhase p) { return p == StartPhase::Rest ? 3 : 2; }

namespace {

Eigen::Vector3d vec3(const io::Node& n) { return {n[0].number(), n[1].number(), n[2].number()}; }
Eigen::Vector2d vec2(const io::Node& n) { return {n[0].number(), n[1].number()}; }

std::optional<double> positive_opt(const io::Node& parent, const char* key) {
  if (!parent.has(key)) return std::nullopt;
  const io::Node n = parent[key];
  const double v = n.number();
  if (!(v > 0)) n.fail("expected a positive duration, got " + n.json().dump());
  return v;
}

// The source document without the fields Footsteps holds (FootstepsDocument::extra).
io::Json uninterpreted(const io::Json& root) {
  io::Json extra = root;
  // (a "feasibility" block describes the document it is in: whoever writes the walk again
  // checks it again)
  for (const char* key : {"schema", "gravity", "com_height", "com_z", "timing", "zmp_offset", "start", "feasibility"})
    extra.erase(key);
  for (io::Json& step : extra["steps"])
    for (const char* key : {"side", "position", "yaw", "single_support", "double_support", "bounds"}) step.erase(key);
  return extra;
}

// Whether "qp": {"weights"} of a document are `w` (then it is kept as written).
bool has_weights(const io::Json& j, const std::vector<double>& w) {
  const auto qp = j.find("qp");
  if (qp == j.end() || !qp->is_object()) return false;
  const auto jw = qp->find("weights");
  if (jw == qp->end() || !jw->is_array() || jw->size() != w.size()) return false;
  for (std::size_t i = 0; i < w.size(); ++i)
    if (!(*jw)[i].is_number() || (*jw)[i].get<double>() != w[i]) return false;
  return true;
}

}  // namespace

Footsteps footsteps_from_document(const io::Document& doc) {
  const io::Node root(doc);
  Footsteps f;
  f.source = doc.source;
  f.gravity = root.number_or("gravity", 9.81);
  if (!(f.gravity > 0)) root["gravity"].fail("expected a positive number");

  if (root.has("com_height") == root.has("com_z"))
    root.fail("exactly one of \"com_height\" and \"com_z\" is required");
  if (root.has("com_height")) {
    f.com_height = root["com_height"].number();
    if (!(*f.com_height > 0)) root["com_height"].fail("expected a positive height");
    io::check_plausible_com_height(doc.source + ": /com_height", *f.com_height);
  } else {
    const io::Node z = root["com_z"];
    for (std::size_t i = 0; i < z.size(); ++i) f.com_z.push_back(z[i].number());
    if (root["steps"].is_array() && root["steps"].size() > 0 && root["steps"][0].has("position"))  // above the first foot
      io::check_plausible_com_height(doc.source + ": /com_z/0", f.com_z[0] - root["steps"][0]["position"][2].number());
  }

  const io::Node timing = root["timing"];
  f.timing.single_support = *positive_opt(timing, "single_support");
  f.timing.double_support = *positive_opt(timing, "double_support");
  f.timing.rest_start = positive_opt(timing, "rest_start");
  f.timing.rest_end = positive_opt(timing, "rest_end");
  f.timing.first = positive_opt(timing, "first");

  if (root.has("zmp_offset")) {
    const io::Node off = root["zmp_offset"];
    if (off.has("ini")) f.zmp_ini = vec3(off["ini"]);
    if (off.has("end")) f.zmp_end = vec3(off["end"]);
  }

  if (root.has("start")) {
    const io::Node start = root["start"];
    const std::string phase = start["phase"].string();
    f.phase = phase == "single" ? StartPhase::Single : phase == "double" ? StartPhase::Double : StartPhase::Rest;
    if (start.has("com")) {
      const io::Node com = start["com"];
      f.start_com = std::array<AxisCom, 2>{vec2(com["x"]), vec2(com["y"])};
    }
    if (start.has("zmp")) f.start_zmp = vec2(start["zmp"]);
  }

  const io::Node steps = root["steps"];
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const io::Node s = steps[i];
    Step st;
    if (s.has("side")) st.side = s["side"].string() == "left" ? Side::Left : Side::Right;
    st.position = vec3(s["position"]);
    st.yaw = s.number_or("yaw", 0.0);
    io::check_plausible_angle(doc.source + ": " + io::pointer_string(s.path() / "yaw"), st.yaw);
    st.single_support = positive_opt(s, "single_support");
    st.double_support = positive_opt(s, "double_support");
    if (s.has("bounds")) {
      const io::Node b = s["bounds"];
      const char* names[2] = {"x", "y"};
      for (int a = 0; a < 2; ++a) {
        if (!b.has(names[a])) continue;
        const io::Node iv = b[names[a]];
        std::array<double, 2> lohi{iv[0].number(), iv[1].number()};
        if (lohi[0] > lohi[1]) iv.fail("expected [lo, hi] with lo <= hi");
        st.bounds[a] = lohi;
      }
    }
    f.steps.push_back(st);
  }

  if (root.has("qp") && root["qp"].has("weights")) {
    const io::Node w = root["qp"]["weights"];
    f.qp_weights.emplace();
    for (std::size_t i = 0; i < w.size(); ++i) f.qp_weights->push_back(w[i].number());
  }

  if (f.steps.size() < min_steps(f.phase))
    steps.fail(std::string("a \"") + to_string(f.phase) + "\" plan needs at least " +
               std::to_string(min_steps(f.phase)) + " steps, got " + std::to_string(f.steps.size()));
  if (f.phase == StartPhase::Rest) {
    if (!f.timing.rest_start) timing.fail("missing required field \"rest_start\" (needed by a \"rest\" plan)");
    if (!f.timing.rest_end) timing.fail("missing required field \"rest_end\" (needed by a \"rest\" plan)");
    if (f.start_com) root["start"]["com"].fail("a \"rest\" plan starts at rest: \"com\" is not allowed");
  }
  return f;
}

FootstepsDocument footsteps_document(const io::Document& doc) {
  return {footsteps_from_document(doc), uninterpreted(doc.root)};
}

Footsteps load_footsteps(const std::string& path) {
  return footsteps_from_document(io::load_document(path, "footsteps"));
}

FootstepsDocument load_footsteps_document(const std::string& path) {
  return footsteps_document(io::load_document(path, "footsteps"));
}

io::Json footsteps_to_json(const Footsteps& f, const io::Json& extra) {
  io::Json j = extra.is_object() ? extra : io::Json::object();
  j["schema"] = "gaitkit.footsteps/1";
  j["gravity"] = f.gravity;
  if (f.com_height) {
    j["com_height"] = *f.com_height;
    j.erase("com_z");
  } else {
    j["com_z"] = f.com_z;
    j.erase("com_height");
  }
  io::Json& t = j["timing"];
  t["single_support"] = f.timing.single_support;
  t["double_support"] = f.timing.double_support;
  if (f.timing.rest_start) t["rest_start"] = *f.timing.rest_start; else t.erase("rest_start");
  if (f.timing.rest_end) t["rest_end"] = *f.timing.rest_end; else t.erase("rest_end");
  if (f.timing.first) t["first"] = *f.timing.first; else t.erase("first");
  j["zmp_offset"] = {{"ini", {f.zmp_ini.x(), f.zmp_ini.y(), f.zmp_ini.z()}},
                     {"end", {f.zmp_end.x(), f.zmp_end.y(), f.zmp_end.z()}}};
  io::Json start = {{"phase", to_string(f.phase)}};
  if (f.start_com)
    start["com"] = {{"x", {(*f.start_com)[0](0), (*f.start_com)[0](1)}},
                    {"y", {(*f.start_com)[1](0), (*f.start_com)[1](1)}}};
  if (f.start_zmp) start["zmp"] = {f.start_zmp->x(), f.start_zmp->y()};
  j["start"] = start;
  io::Json old_steps = j.contains("steps") && j["steps"].is_array() ? j["steps"] : io::Json::array();
  io::Json steps = io::Json::array();
  for (std::size_t i = 0; i < f.steps.size(); ++i) {
    const Step& s = f.steps[i];
    io::Json js = i < old_steps.size() && old_steps[i].is_object() ? old_steps[i] : io::Json::object();
    if (s.side != Side::Unspecified) js["side"] = to_string(s.side); else js.erase("side");
    js["position"] = {s.position.x(), s.position.y(), s.position.z()};
    js["yaw"] = s.yaw;
    if (s.single_support) js["single_support"] = *s.single_support; else js.erase("single_support");
    if (s.double_support) js["double_support"] = *s.double_support; else js.erase("double_support");
    io::Json b = io::Json::object();
    const char* names[2] = {"x", "y"};
    for (int a = 0; a < 2; ++a)
      if (s.bounds[a]) b[names[a]] = {(*s.bounds[a])[0], (*s.bounds[a])[1]};
    if (b.empty()) js.erase("bounds"); else js["bounds"] = b;
    steps.push_back(js);
  }
  j["steps"] = steps;
  if (f.qp_weights) {
    if (!has_weights(j, *f.qp_weights)) j["qp"]["weights"] = *f.qp_weights;
  } else if (j.contains("qp") && j["qp"].is_object()) {
    j["qp"].erase("weights");
  }
  return j;
}

}  // namespace gaitkit::plan
