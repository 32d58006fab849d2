#include "gaitkit/robot/robot_json.h"

#include <cmath>

#include "gaitkit/io/plausible.h"
#include "gaitkit/io/text.h"
#include "gaitkit/robot/text.h"

namespace gaitkit::robot {

namespace {

constexpr const char* kLevelingText =
    "whole body rotated by the smallest rotation taking the mean of the two sole normals to +z, "
    "then translated so that the lower sole origin is on z = 0 and the midpoint of the foot origins at x = y = 0";

io::Json vec(const Eigen::Vector2d& v) { return {v.x(), v.y()}; }
io::Json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
io::Json per_side(const std::array<double, 2>& a) {
  return {{"right", a[index(Side::Right)]}, {"left", a[index(Side::Left)]}};
}

Eigen::Vector2d vec2(const io::Node& n) { return {n[0].number(), n[1].number()}; }
Eigen::Vector3d vec3(const io::Node& n) { return {n[0].number(), n[1].number(), n[2].number()}; }
Interval interval(const io::Node& n) {
  const Interval iv{n[0].number(), n[1].number()};
  if (!(iv[0] < iv[1])) n.fail("expected [lo, hi] with lo < hi, got " + n.json().dump());
  return iv;
}

bool close(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::max(std::abs(a), std::abs(b))); }

Side side_of(const std::string& s) { return s == "left" ? Side::Left : Side::Right; }

Foot foot_from(const io::Node& n) {
  Foot f;
  if (n.has("link")) f.link = n["link"].string();
  const io::Node sole = n["sole"];
  f.length = sole["length"].number();
  f.width = sole["width"].number();
  if (sole.has("source")) f.sole_source = sole["source"].string();
  if (sole.has("frame")) {
    f.sole_xyz = vec3(sole["frame"]["xyz"]);
    f.sole_rpy = vec3(sole["frame"]["rpy"]);
  }
  if (n.has("ankle")) f.ankle = vec3(n["ankle"]);
  if (n.has("ankle_height")) {
    const double h = n["ankle_height"].number();
    if (n.has("ankle") && !close(h, f.ankle.z()))
      n["ankle_height"].fail("disagrees with ankle[2] = " + format_number(f.ankle.z()));
    f.ankle.z() = h;
  }
  if (sole.has("center")) {
    f.center = vec2(sole["center"]);
    if (n.has("offset")) {
      const Eigen::Vector2d off = vec2(n["offset"]), want = f.center - f.ankle.head<2>();
      if (!close(off.x(), want.x()) || !close(off.y(), want.y()))
        n["offset"].fail("disagrees with sole/center - ankle[0:2] = [" + format_number(want.x()) + ", " +
                         format_number(want.y()) + "]");
    }
  } else if (n.has("offset")) {
    f.center = vec2(n["offset"]) + f.ankle.head<2>();
  } else {
    f.center = f.ankle.head<2>();  // a hand-written sole is centred under the ankle
  }
  const bool bounds = n.has("bounds");
  complete_foot(f, bounds);
  if (n.has("offset")) f.offset = vec2(n["offset"]);  // exactly as written
  if (bounds) {
    f.bounds_x = interval(n["bounds"]["x"]);
    f.bounds_y = interval(n["bounds"]["y"]);
  }
  if (n.has("position")) f.position = vec3(n["position"]);
  if (n.has("yaw")) f.yaw = n["yaw"].number();
  return f;
}

}  // namespace

io::Json robot_to_json(const Robot& r) {
  io::Json j = {{"schema", "gaitkit.robot/1"}};
  if (!r.name.empty()) j["name"] = r.name;
  if (!r.urdf.empty()) j["urdf"] = r.urdf;
  j["gravity"] = r.gravity;
  j["mass"] = r.mass;
  j["com"] = vec(r.com);
  j["com_height"] = r.com_height;
  j["omega"] = r.omega;
  if (r.step_cycle) j["step_cycle"] = *r.step_cycle;
  if (r.max_step) j["max_step"] = *r.max_step;
  if (r.min_step_width) j["min_step_width"] = *r.min_step_width;
  if (r.max_step_length) j["max_step_length"] = *r.max_step_length;
  if (r.max_step_width) j["max_step_width"] = *r.max_step_width;
  for (Side s : kSides) {
    const Foot& f = r.foot(s);
    io::Json jf = io::Json::object();
    if (!f.link.empty()) jf["link"] = f.link;
    io::Json sole = {{"length", f.length}, {"width", f.width}, {"center", vec(f.center)}};
    if (!f.sole_source.empty()) sole["source"] = f.sole_source;
    if (!f.link.empty()) sole["frame"] = {{"xyz", vec(f.sole_xyz)}, {"rpy", vec(f.sole_rpy)}};
    jf["sole"] = sole;
    jf["ankle"] = vec(f.ankle);
    jf["ankle_height"] = f.ankle_height();
    jf["offset"] = vec(f.offset);
    jf["bounds"] = {{"x", {f.bounds_x[0], f.bounds_x[1]}}, {"y", {f.bounds_y[0], f.bounds_y[1]}}};
    if (f.position) jf["position"] = vec(*f.position);
    if (f.yaw) jf["yaw"] = *f.yaw;
    j["feet"][to_string(s)] = jf;
  }
  j["ft_sensors"] = io::Json::array();
  for (const FtSensor& f : r.ft_sensors) {
    io::Json js = io::Json::object();
    if (!f.name.empty()) js["name"] = f.name;
    if (!f.parent.empty()) js["parent"] = f.parent;
    if (f.foot) js["foot"] = to_string(*f.foot);
    if (f.offset) js["offset"] = vec(*f.offset);
    js["height"] = f.height;
    if (f.position) js["position"] = vec(*f.position);
    j["ft_sensors"].push_back(js);
  }
  if (r.imu) {
    j["imu"] = {{"name", r.imu->name}, {"position", vec(r.imu->position)}};
    if (!r.imu->parent.empty()) j["imu"]["parent"] = r.imu->parent;
  }
  if (!r.posture.joints.empty() || r.posture.source != "<posture>" || !r.posture.name.empty()) {
    io::Json p = io::Json::object();
    if (r.posture.source != "<posture>") p["source"] = r.posture.source;
    if (!r.posture.name.empty()) p["name"] = r.posture.name;
    p["joints"] = io::Json::object();
    for (const auto& [name, v] : r.posture.joints) p["joints"][name] = v;
    j["posture"] = p;
  }
  if (r.leveling) {
    const Leveling& l = *r.leveling;
    j["leveling"] = {{"method", Leveling::kMethod}, {"description", kLevelingText}, {"axis", vec(l.axis)},
                     {"angle", l.angle}, {"sole_tilt", per_side(l.sole_tilt)}, {"sole_z", per_side(l.sole_z)}};
  }
  return j;
}

Robot robot_from_document(const io::Document& doc) {
  const io::Node root(doc);
  Robot r;
  if (root.has("name")) r.name = root["name"].string();
  if (root.has("urdf")) r.urdf = root["urdf"].string();
  r.gravity = root.number_or("gravity", 9.81);
  r.mass = root["mass"].number();
  r.com_height = root["com_height"].number();
  if (!(r.mass > 0)) root["mass"].fail("expected a positive mass");
  if (!(r.com_height > 0)) root["com_height"].fail("expected a positive height");
  io::check_plausible_com_height(doc.source + ": /com_height", r.com_height);
  r.com = Eigen::Vector3d(0, 0, r.com_height);
  if (root.has("com")) {
    r.com = vec3(root["com"]);
    if (!close(r.com.z(), r.com_height))
      root["com_height"].fail("disagrees with com[2] = " + format_number(r.com.z()));
  }
  r.omega = lipm_omega(r.gravity, r.com_height);
  if (!std::isfinite(r.omega))  // e.g. com_height 5.81e-315: gravity / com_height overflows
    root["com_height"].fail("too small: omega = sqrt(gravity / com_height) is not finite");
  if (root.has("omega")) {
    const double w = root["omega"].number();
    if (!close(w, r.omega))
      root["omega"].fail("disagrees with sqrt(gravity / com_height) = " + format_number(r.omega));
    r.omega = w;
  }
  if (root.has("step_cycle")) r.step_cycle = root["step_cycle"].number();
  if (root.has("max_step")) r.max_step = root["max_step"].number();
  if (root.has("min_step_width")) r.min_step_width = root["min_step_width"].number();
  if (root.has("max_step_length")) r.max_step_length = root["max_step_length"].number();
  if (root.has("max_step_width")) r.max_step_width = root["max_step_width"].number();
  if (r.min_step_width && r.max_step_width && *r.max_step_width < *r.min_step_width)
    root["max_step_width"].fail("smaller than min_step_width = " + format_number(*r.min_step_width));

  if (root.has("feet") == root.has("sole"))
    root.fail(root.has("feet") ? "give either \"feet\" or the shorthand \"sole\", not both"
                               : "missing required field \"feet\" (or the shorthand \"sole\")");
  if (root.has("feet")) {
    if (root.has("ankle_height")) root["ankle_height"].fail("the shorthand goes with \"sole\", not \"feet\"");
    for (Side s : kSides) r.foot(s) = foot_from(root["feet"][to_string(s)]);
  } else {
    Foot f;
    f.length = root["sole"]["length"].number();
    f.width = root["sole"]["width"].number();
    f.ankle.z() = root.number_or("ankle_height", 0.0);
    complete_foot(f, false);
    r.feet = {f, f};
  }

  if (root.has("ft_sensors") && root.has("ft_height"))
    root.fail("give either \"ft_sensors\" or the shorthand \"ft_height\", not both");
  if (root.has("ft_height")) {
    const double h = root["ft_height"].number();
    for (Side s : kSides) {
      FtSensor f;
      f.name = std::string(to_string(s)) + "_ft";
      f.foot = s;
      f.offset = Eigen::Vector3d(0, 0, h);
      f.height = h;
      r.ft_sensors.push_back(f);
    }
  }
  if (root.has("ft_sensors")) {
    const io::Node list = root["ft_sensors"];
    for (std::size_t i = 0; i < list.size(); ++i) {
      const io::Node n = list[i];
      FtSensor f;
      if (n.has("name")) f.name = n["name"].string();
      if (n.has("parent")) f.parent = n["parent"].string();
      if (n.has("foot")) f.foot = side_of(n["foot"].string());
      f.height = n["height"].number();
      if (n.has("offset")) {
        if (!f.foot) n["offset"].fail("an offset is relative to a foot: \"foot\" is missing");
        f.offset = vec3(n["offset"]);
        if (!close(f.offset->z(), f.height)) n["height"].fail("disagrees with offset[2] = " + format_number(f.offset->z()));
      }
      if (n.has("position")) f.position = vec3(n["position"]);
      r.ft_sensors.push_back(f);
    }
  }
  if (root.has("imu")) {
    const io::Node n = root["imu"];
    Imu imu;
    imu.name = n["name"].string();
    if (n.has("parent")) imu.parent = n["parent"].string();
    if (n.has("position")) imu.position = vec3(n["position"]);
    r.imu = imu;
  }
  if (root.has("posture")) {
    const io::Node n = root["posture"];
    if (n.has("source")) r.posture.source = n["source"].string();
    if (n.has("name")) r.posture.name = n["name"].string();
    if (n.has("joints")) {
      const io::Node js = n["joints"];
      for (auto it = js.json().begin(); it != js.json().end(); ++it) r.posture.joints[it.key()] = js[it.key()].number();
    }
  }
  if (root.has("leveling")) {
    const io::Node n = root["leveling"];
    Leveling l;
    l.axis = vec3(n["axis"]);
    l.angle = n["angle"].number();
    for (Side s : kSides) {
      if (n.has("sole_tilt")) l.sole_tilt[index(s)] = n["sole_tilt"][to_string(s)].number();
      if (n.has("sole_z")) l.sole_z[index(s)] = n["sole_z"][to_string(s)].number();
    }
    r.leveling = l;
  }
  return r;
}

Robot load_robot(const std::string& path) {
  const std::string text = io::read_text(path);
  const std::string_view head = io::trim(text);
  if (head.rfind("<", 0) == 0)  // XML: a URDF (or another model file) where the document belongs
    throw InputError(io::source_name(path) + ": an XML file (a URDF?), not a gaitkit.robot/1 document: make one with "
                     "`gait-robot describe " + (path == "-" ? std::string("ROBOT.urdf") : path) + " -o robot.json`");
  return robot_from_document(io::parse_document(text, io::source_name(path), "robot"));
}

}  // namespace gaitkit::robot
