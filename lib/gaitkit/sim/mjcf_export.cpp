#include "gaitkit/sim/mjcf_export.h"

#include <fnmatch.h>

#include <mujoco/mujoco.h>
#include <tinyxml.h>  // TinyXML v1, the XML library of bookworm's urdfdom (see robot/sole.cpp)

#include <cmath>
#include <set>
#include <sstream>

#include "gaitkit/io/error.h"
#include "gaitkit/io/text.h"
#include "gaitkit/robot/describe.h"
#include "gaitkit/robot/kinematics.h"
#include "gaitkit/sim/mujoco_model.h"

#ifndef GAITKIT_VERSION
#define GAITKIT_VERSION "unknown"
#endif

namespace gaitkit::sim {

std::pair<std::string, double> parse_effort_override(const std::string& text) {
  const auto eq = text.rfind('=');
  const std::optional<double> v = eq == std::string::npos ? std::nullopt : io::parse_number(text.substr(eq + 1));
  if (eq == std::string::npos || eq == 0 || !v || !(*v > 0) || !std::isfinite(*v))
    throw InputError("--effort: '" + text + "': expected JOINT=LIMIT, a joint name or glob and a positive force limit (N m)");
  return {text.substr(0, eq), *v};
}

const char* gaitkit_version() { return GAITKIT_VERSION; }

namespace {

using io::format_number;
using robot::Side;
constexpr std::array<const char*, 2> kPrefix{"rf", "lf"};  // by robot::index(Side)

// Contact parameters of every geom (MuJoCo's defaults, written out so the file says them).
constexpr const char* kFriction = "1 0.005 0.0001";
constexpr const char* kSolref = "0.02 1";
constexpr const char* kSolimp = "0.9 0.95 0.001";
constexpr double kSiteSize = 0.005;

std::string nums(const double* v, int n) {
  std::string s;
  for (int i = 0; i < n; ++i) {
    if (i) s += ' ';
    s += format_number(v[i] == 0 ? 0.0 : v[i]);  // no "-0"
  }
  return s;
}
std::string nums(const Eigen::Vector3d& v) { return nums(v.data(), 3); }
std::string quat_text(const Eigen::Quaterniond& rot) {
  const Eigen::Quaterniond q = rot.normalized();
  const double v[4] = {q.w(), q.x(), q.y(), q.z()};
  return nums(v, 4);
}
Eigen::Vector3d vec3(const mjtNum* p) { return Eigen::Vector3d(p[0], p[1], p[2]); }
Eigen::Quaterniond quat(const mjtNum* p) { return Eigen::Quaterniond(p[0], p[1], p[2], p[3]); }

using Attributes = std::initializer_list<std::pair<const char*, std::string>>;

// Appends <name a="v" .../> to parent.
TiXmlElement* add(TiXmlNode* parent, const char* name, Attributes attributes = {}) {
  TiXmlElement* e = parent->InsertEndChild(TiXmlElement(name))->ToElement();
  for (const auto& [a, v] : attributes) e->SetAttribute(a, v);
  return e;
}

// --- 1. The URDF MuJoCo reads -----------------------------------------------------------

bool simple_shape(const TiXmlElement* collision) {
  const TiXmlElement* g = collision->FirstChildElement("geometry");
  const TiXmlElement* shape = g ? g->FirstChildElement() : nullptr;
  if (!shape) return false;
  const std::string v = shape->Value();
  return v == "box" || v == "cylinder" || v == "sphere";
}

std::string mujoco_urdf(const std::string& text, const robot::Model& model, const std::set<std::string>& bare) {
  TiXmlDocument doc;
  doc.Parse(text.c_str());
  TiXmlElement* root = doc.RootElement();
  if (doc.Error() || !root) throw InputError(model.source + ": " + doc.ErrorDesc());
  for (TiXmlNode* n = root->FirstChild(); n;) {
    TiXmlNode* next = n->NextSibling();
    TiXmlElement* e = n->ToElement();
    const std::string kind = e ? e->Value() : "";
    if (e && kind != "link" && kind != "joint") {
      root->RemoveChild(n);  // materials, transmissions, gazebo, sensor, mujoco blocks
    } else if (kind == "link") {
      const char* name = e->Attribute("name");
      const bool bare_link = name && bare.count(name);
      for (TiXmlNode* c = e->FirstChild(); c;) {
        TiXmlNode* next_c = c->NextSibling();
        const TiXmlElement* ce = c->ToElement();
        const std::string v = ce ? ce->Value() : "";
        if (v == "visual" || (v == "collision" && (bare_link || !simple_shape(ce)))) e->RemoveChild(c);
        c = next_c;
      }
    }
    n = next;
  }
  TiXmlElement mujoco("mujoco");
  add(&mujoco, "compiler", {{"fusestatic", "false"}, {"inertiafromgeom", "false"}, {"discardvisual", "false"}});
  root->InsertBeforeChild(root->FirstChild(), mujoco);
  TiXmlElement world("link");
  world.SetAttribute("name", "world");
  root->InsertEndChild(world);
  TiXmlElement* joint = add(root, "joint", {{"name", "root"}, {"type", "floating"}});
  add(joint, "parent", {{"link", "world"}});
  add(joint, "child", {{"link", model.links[model.root].name}});
  TiXmlPrinter printer;
  doc.Accept(&printer);
  return printer.CStr();
}

// --- 2. What the export needs from the robot --------------------------------------------

struct FootParts {
  int foot_link = -1, sensor_link = -1;
  Eigen::Isometry3d sole_in_sensor;  // sole frame in the sensor link frame
  Eigen::Vector3d foot_origin_in_sole;
};

FootParts foot_parts(const robot::Model& model, const robot::Robot& robot, Side side,
                     const std::vector<Eigen::Isometry3d>& T) {
  const std::string where = model.source + ": --mjcf: ";
  FootParts p;
  const robot::Foot& f = robot.foot(side);
  p.foot_link = model.find_link(f.link);
  if (p.foot_link < 0) throw InputError(where + "no foot link named '" + f.link + "'");
  const robot::FtSensor* ft = robot.ft_sensor(side);
  if (!ft)
    throw InputError(where + "no force/torque sensor frame on the " + robot::to_string(side) +
                     " foot (give --ft LINK)");
  p.sensor_link = model.find_link(ft->name);
  if (p.sensor_link < 0) throw InputError(where + "no link named '" + ft->name + "'");
  for (int l = p.sensor_link; l != p.foot_link;) {
    const int j = model.links[l].parent_joint;
    if (j < 0 || model.joints[j].type != robot::JointType::Fixed)
      throw InputError(where + "force/torque sensor frame '" + ft->name + "' is not rigidly attached to foot link '" +
                       f.link + "'");
    l = model.joints[j].parent;
  }
  p.sole_in_sensor = T[p.sensor_link].inverse() * T[p.foot_link] * f.sole_in_link();
  p.foot_origin_in_sole = Eigen::Vector3d(f.ankle.x(), f.ankle.y(), 0);
  return p;
}

// --- 3. The MJCF -------------------------------------------------------------------------

struct Writer {
  const mjModel* m;
  const robot::Model& model;
  const robot::Robot& robot;
  const MjcfOptions& opt;
  robot::JointValues q;
  Eigen::Isometry3d root_pose;
  std::array<FootParts, 2> feet;
  int imu_link = -1;
  std::vector<std::vector<int>> children;  // body tree of m

  double value(const char* joint) const {
    const int j = model.find_joint(joint);
    return j < 0 ? 0.0 : q[j];
  }

  void body(TiXmlElement* parent, int b) {
    TiXmlElement* e = add(parent, "body");
    const std::string name = mj_id2name(m, mjOBJ_BODY, b) ? mj_id2name(m, mjOBJ_BODY, b) : "";
    if (!name.empty()) e->SetAttribute("name", name);
    // The body frame at the posture: origin * (joint motion at its posture value).
    Eigen::Vector3d pos = vec3(m->body_pos + 3 * b);
    Eigen::Quaterniond rot = quat(m->body_quat + 4 * b);
    std::vector<int> joints;
    for (int j = 0; j < m->njnt; ++j)
      if (m->jnt_bodyid[j] == b) joints.push_back(j);
    for (int j : joints) {
      const Eigen::Vector3d axis = vec3(m->jnt_axis + 3 * j), jpos = vec3(m->jnt_pos + 3 * j);
      const double v = m->jnt_type[j] == mjJNT_FREE ? 0 : value(mj_id2name(m, mjOBJ_JOINT, j));
      if (m->jnt_type[j] == mjJNT_FREE) {
        pos = root_pose.translation();
        rot = Eigen::Quaterniond(root_pose.linear());
      } else if (m->jnt_type[j] == mjJNT_HINGE) {
        const Eigen::Quaterniond r(Eigen::AngleAxisd(v, axis));
        pos += rot * (jpos - r * jpos);
        rot = rot * r;
      } else if (m->jnt_type[j] == mjJNT_SLIDE) {
        pos += rot * (axis * v);
      }
    }
    e->SetAttribute("pos", nums(pos));
    e->SetAttribute("quat", quat_text(rot.normalized()));
    if (m->body_mass[b] > 0) {
      add(e, "inertial",
          {{"pos", nums(m->body_ipos + 3 * b, 3)},
           {"quat", nums(m->body_iquat + 4 * b, 4)},
           {"mass", format_number(m->body_mass[b])},
           {"diaginertia", nums(m->body_inertia + 3 * b, 3)}});
    }
    for (int j : joints) joint(e, j);
    for (int g = 0; g < m->ngeom; ++g)
      if (m->geom_bodyid[g] == b) geom(e, g);
    const int link = model.find_link(name);
    for (Side side : robot::kSides) {
      const FootParts& f = feet[robot::index(side)];
      if (link != f.sensor_link) continue;
      sole(e, side, f);
    }
    if (link == imu_link) site(e, "imu", Eigen::Isometry3d::Identity());
    for (int c : children[b]) body(e, c);
  }

  void joint(TiXmlElement* body, int j) {
    TiXmlElement* e = add(body, "joint");
    const char* name = mj_id2name(m, mjOBJ_JOINT, j);
    if (name) e->SetAttribute("name", name);
    if (m->jnt_type[j] == mjJNT_FREE) {
      for (const auto& [a, v] : Attributes{{"type", "free"}, {"limited", "false"}, {"damping", "0"}, {"armature", "0"}})
        e->SetAttribute(a, v);
      return;
    }
    if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE)
      throw InputError(model.source + ": --mjcf: joint '" + (name ? name : "") + "' is neither revolute nor prismatic");
    e->SetAttribute("type", m->jnt_type[j] == mjJNT_HINGE ? "hinge" : "slide");
    e->SetAttribute("pos", nums(m->jnt_pos + 3 * j, 3));
    e->SetAttribute("axis", nums(m->jnt_axis + 3 * j, 3));
    e->SetAttribute("ref", format_number(name ? value(name) : 0.0));
    e->SetAttribute("limited", m->jnt_limited[j] ? "true" : "false");
    if (m->jnt_limited[j]) e->SetAttribute("range", nums(m->jnt_range + 2 * j, 2));
    e->SetAttribute("damping", format_number(opt.damping));
    e->SetAttribute("armature", format_number(opt.armature));
  }

  void geom(TiXmlElement* body, int g) {
    static const std::map<int, std::pair<const char*, int>> kTypes{{mjGEOM_BOX, {"box", 3}},
                                                                   {mjGEOM_CYLINDER, {"cylinder", 2}},
                                                                   {mjGEOM_SPHERE, {"sphere", 1}},
                                                                   {mjGEOM_CAPSULE, {"capsule", 2}},
                                                                   {mjGEOM_ELLIPSOID, {"ellipsoid", 3}}};
    const auto t = kTypes.find(m->geom_type[g]);
    if (t == kTypes.end()) return;
    add(body, "geom",
        {{"type", t->second.first},
         {"size", nums(m->geom_size + 3 * g, t->second.second)},
         {"pos", nums(m->geom_pos + 3 * g, 3)},
         {"quat", nums(m->geom_quat + 4 * g, 4)}});
  }

  void site(TiXmlElement* body, const std::string& name, const Eigen::Isometry3d& pose) {
    add(body, "site",
        {{"name", name}, {"pos", nums(pose.translation())}, {"quat", quat_text(Eigen::Quaterniond(pose.linear()))}});
  }

  void sole(TiXmlElement* body, Side side, const FootParts& f) {
    const robot::Foot& foot = robot.foot(side);
    const std::string p = kPrefix[robot::index(side)];
    const double h = opt.sole_thickness;
    add(body, "geom",
        {{"name", p + "_sole"},
         {"type", "box"},
         {"size", nums(Eigen::Vector3d(foot.length / 2, foot.width / 2, h / 2))},
         {"pos", nums(f.sole_in_sensor * Eigen::Vector3d(foot.center.x(), foot.center.y(), h / 2))},
         {"quat", quat_text(Eigen::Quaterniond(f.sole_in_sensor.linear()))}});
    site(body, p + "_sensor", Eigen::Isometry3d::Identity());
    site(body, p + "_sole_site", f.sole_in_sensor);
    Eigen::Isometry3d origin = f.sole_in_sensor;
    origin.translation() = f.sole_in_sensor * f.foot_origin_in_sole;
    site(body, p + "_foot_origin", origin);
  }
};

std::string header_comment(const robot::Model& model, const robot::Robot& robot, const MjcfOptions& opt) {
  std::ostringstream c;
  const auto& R = robot.foot(Side::Right);
  const auto& L = robot.foot(Side::Left);
  c << "\n  MuJoCo model of '" << robot.name << "' (" << robot::base_name(model.source) << ") for the gaitkit MuJoCo plant.\n"
    << "  Generated by gaitkit " << gaitkit_version() << ", gait-robot describe --mjcf; the command is in\n"
    << "  <custom><text name=\"gaitkit_command\"> below (an XML comment cannot hold two hyphens in a row).\n"
    << "  Do not edit by hand: regenerate it (data/robots/README.md).\n\n"
    << "  Contract (lib/gaitkit/sim/mjcf_export.h; rf = right foot, lf = left foot):\n"
    << "  - free joint 'root' on the root link '" << model.links[model.root].name << "'. qpos0 is the posture '"
    << robot.posture.name << "' of the robot document,\n"
    << "    leveled as gait-robot levels it (soles on z = 0, foot origins' midpoint at x = y = 0): bodies written at\n"
    << "    the posture, joint ref = posture value, so qpos is the URDF joint angle.\n"
    << "  - keyframe 'init' = qpos0 with ctrl = the posture: reset with mj_resetDataKeyframe (mj_resetData\n"
    << "    leaves ctrl = 0 and the actuators pull every joint to 0).\n"
    << "  - sole boxes 'rf_sole' (" << R.length << " x " << R.width << " m) and 'lf_sole' (" << L.length << " x " << L.width
    << " m), " << opt.sole_thickness << " m thick,\n"
    << "    bottom face on the sole plane, massless, on the F/T sensor link bodies (below the sensors):\n"
    << "    '" << robot.ft_sensor(Side::Right)->name << "', '" << robot.ft_sensor(Side::Left)->name << "'.\n"
    << "  - collisions: world geoms (floor, terrain) contype 1 conaffinity 0; robot geoms (the soles and the\n"
    << "    URDF's box/cylinder/sphere collisions of the other links) contype 0 conaffinity 1: the robot touches\n"
    << "    the world only, never itself. Any contact of a non-sole geom with the world is a fall.\n"
    << "  - sites: rf_sensor, lf_sensor (F/T frames); rf_sole_site, lf_sole_site (sole frames, z out of the\n"
    << "    sole); rf_foot_origin, lf_foot_origin (foot origins, sole axes); imu ('" << robot.imu->name << "').\n"
    << "  - sensors: rf_force, rf_torque, lf_force, lf_torque at rf_/lf_sensor (MuJoCo: site frame, force and\n"
    << "    torque about the site that the parent body exerts on the sensor body's subtree; the ground reaction\n"
    << "    on the foot, gaitkit's F/T wrench, is minus that rotated to the world: sim::ft_wrench);\n"
    << "    imu_acc (accelerometer, reads +g up at rest), imu_gyro, imu_quat (framequat of the imu site).\n"
    << "  - actuators: one PD servo per moving non-mimic URDF joint, named as the joint (general actuator,\n"
    << "    force kp (u - q) - kv q', affine bias): kp " << opt.kp << " N m/rad, kv " << opt.kv << " N m s/rad,\n"
    << "    ctrlrange = URDF limits, forcerange = +-URDF effort (forcelimited); joints: damping " << opt.damping << " N m s/rad,\n"
    << "    armature " << opt.armature << " kg m^2, range = URDF limits.\n"
    << "    Why: a stiff position servo (HRP-2's are) whose D term acts on the velocity error: the controller\n"
    << "    (sim::MujocoPlant) leads the target, u = q_ref + (kv + damping) q'_ref / kp, so the damping does not\n"
    << "    resist the commanded motion (as joint damping, 300 N m s/rad took a swing leg's whole 300 N m effort\n"
    << "    at 3 rad/s and it never reached its step); kv damps the body rocking on the stance ankle (with\n"
    << "    kv = 100 the measured ZMP swung +-0.13 m in every single support); the implicit integrator takes kv\n"
    << "    and the damping (the gear's friction) implicitly, so they are stable at 1 ms on the lightest links;\n"
    << "    the armature (rotor inertia) keeps kp dt^2 / (I + armature) <= 0.3 there.\n"
    << "    Mimic joints follow their master by an equality constraint.\n"
    << "  - option: timestep " << opt.timestep << " s, integrator implicit, cone pyramidal, gravity 0 0 -" << robot.gravity
    << ".\n"
    << "  - contacts (every geom): condim 3, friction " << kFriction << " (sliding, torsional, rolling),\n"
    << "    solref " << kSolref << ", solimp " << kSolimp << " (MuJoCo's defaults); box-plane: 4 points per sole.\n"
    << "  - floor: plane 'floor' on z = 0.\n"
    << "  Masses and inertias are the URDF's as MuJoCo's URDF reader takes them (principal axes), written at full\n"
    << "  precision; mass " << format_number(robot.mass) << " kg.\n";
  return c.str();
}

// <compiler>, <option>, <size>, <custom>, <default>: everything before the bodies.
void preamble(TiXmlElement* mj, const robot::Robot& robot, const MjcfOptions& opt) {
  add(mj, "compiler", {{"angle", "radian"}, {"inertiafromgeom", "false"}, {"fusestatic", "false"}});
  add(mj, "option",
      {{"timestep", format_number(opt.timestep)},
       {"gravity", "0 0 " + format_number(-robot.gravity)},
       {"integrator", "implicit"},
       {"cone", "pyramidal"}});
  add(mj, "size", {{"njmax", "1000"}, {"nconmax", "200"}});
  add(add(mj, "custom"), "text",
      {{"name", "gaitkit_command"}, {"data", opt.command.empty() ? "gait-robot describe --mjcf" : opt.command}});
  TiXmlElement* defaults = add(mj, "default");
  add(defaults, "geom",
      {{"contype", "0"},
       {"conaffinity", "1"},
       {"condim", "3"},
       {"friction", kFriction},
       {"solref", kSolref},
       {"solimp", kSolimp}});
  add(defaults, "site", {{"size", format_number(kSiteSize)}});
}

// <equality> for the mimic joints and <actuator>; returns the actuated joints' posture values.
std::vector<double> actuators(TiXmlElement* mj, const Writer& w) {
  const mjModel* m = w.m;
  std::vector<double> ctrl;
  TiXmlElement* equality = nullptr;
  TiXmlElement* list = add(mj, "actuator");
  std::vector<bool> matched(w.opt.effort.size(), false);
  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) continue;
    const std::string name = mj_id2name(m, mjOBJ_JOINT, j);
    const robot::Joint& uj = w.model.joints[w.model.find_joint(name)];
    if (uj.mimic) {
      if (!equality) equality = mj->InsertBeforeChild(list, TiXmlElement("equality"))->ToElement();
      add(equality, "joint",
          {{"name", "mimic_" + name},
           {"joint1", name},
           {"joint2", uj.mimic->joint},
           {"polycoef", format_number(uj.mimic->offset) + " " + format_number(uj.mimic->multiplier) + " 0 0 0"}});
      continue;
    }
    // a PD servo: force = kp (u - q) - kv q' (MuJoCo's general actuator, affine bias); the
    // integrator takes its velocity term implicitly
    TiXmlElement* a = add(list, "general",
                          {{"name", name},
                           {"joint", name},
                           {"gainprm", format_number(w.opt.kp)},
                           {"biasprm", "0 " + format_number(-w.opt.kp) + " " + format_number(-w.opt.kv)},
                           {"biastype", "affine"}});
    a->SetAttribute("ctrllimited", m->jnt_limited[j] ? "true" : "false");
    if (m->jnt_limited[j]) a->SetAttribute("ctrlrange", nums(m->jnt_range + 2 * j, 2));
    std::optional<double> effort = uj.effort;
    for (std::size_t k = 0; k < w.opt.effort.size(); ++k)
      if (fnmatch(w.opt.effort[k].first.c_str(), name.c_str(), 0) == 0) effort = w.opt.effort[k].second, matched[k] = true;
    a->SetAttribute("forcelimited", effort ? "true" : "false");
    if (effort) a->SetAttribute("forcerange", format_number(-*effort) + " " + format_number(*effort));
    ctrl.push_back(w.value(name.c_str()));
  }
  for (std::size_t k = 0; k < matched.size(); ++k)
    if (!matched[k])
      throw InputError("--effort: '" + w.opt.effort[k].first + "' matches no actuated joint of the URDF");
  return ctrl;
}

void sensors(TiXmlElement* mj) {
  TiXmlElement* list = add(mj, "sensor");
  for (const char* p : kPrefix)
    for (const char* kind : {"force", "torque"})
      add(list, kind, {{"name", std::string(p) + "_" + kind}, {"site", std::string(p) + "_sensor"}});
  for (const auto& [kind, name] : {std::pair{"accelerometer", "imu_acc"}, std::pair{"gyro", "imu_gyro"}})
    add(list, kind, {{"name", name}, {"site", "imu"}});
  add(list, "framequat", {{"name", "imu_quat"}, {"objtype", "site"}, {"objname", "imu"}});
}

std::string print(const TiXmlDocument& doc) {
  TiXmlPrinter printer;
  printer.SetIndent("  ");
  doc.Accept(&printer);
  return printer.CStr();
}

// The written model against gaitkit's reading: mass, COM at the keyframe, soles.
void check(const std::string& mjcf, const robot::Model& model, const robot::Robot& robot) {
  const std::string source = model.source + " (MJCF)";
  const MjModelPtr m = compile_mujoco_text(mjcf, source);
  const MujocoIndex index = index_mujoco_model(m.get(), source);
  const MjDataPtr d(mj_makeData(m.get()));
  reset_to_init(m.get(), d.get(), index);
  const Eigen::Vector3d com = vec3(d->subtree_com + 3 * index.root_body);
  const double mass = mj_getTotalmass(m.get()), want = model.total_mass();
  if (std::abs(mass - want) > 1e-9 * want || (com - robot.com).norm() > 1e-6)
    throw InputError(model.source + ": MuJoCo reads a mass of " + format_number(mass) + " kg and a COM at (" +
                     nums(com) + ") where gaitkit reads " + format_number(want) + " kg at (" + nums(robot.com) + ")");
  for (Side side : robot::kSides) {
    const double z = d->site_xpos[3 * index.sole_site[robot::index(side)] + 2];
    if (std::abs(z - robot.leveling->sole_z[robot::index(side)]) > 1e-9)
      throw std::logic_error("mjcf_from_urdf: the " + std::string(robot::to_string(side)) + " sole is at z = " +
                             format_number(z));
  }
}

}  // namespace

std::string mjcf_from_urdf(const std::string& urdf_text, const robot::Model& model, const robot::Robot& robot,
                           const MjcfOptions& opt) {
  const std::string where = model.source + ": --mjcf: ";
  if (model.find_link("world") >= 0)
    throw InputError(where + "the URDF has a link named 'world' (a robot fixed to the world); the MuJoCo model needs a "
                             "floating base");
  if (model.find_joint("root") >= 0) throw InputError(where + "the URDF has a joint named 'root', the free joint's name");
  if (!robot.imu) throw InputError(where + "no IMU frame (give --imu LINK)");

  Writer w{nullptr, model, robot, opt, robot::joint_values(model, robot.posture), robot::leveled_root_pose(model, robot),
           {}, model.find_link(robot.imu->name), {}};
  const std::vector<Eigen::Isometry3d> T = robot::forward_kinematics(model, w.q);
  std::set<std::string> bare;
  for (Side side : robot::kSides) {
    w.feet[robot::index(side)] = foot_parts(model, robot, side, T);
    bare.insert(model.links[w.feet[robot::index(side)].foot_link].name);
    bare.insert(model.links[w.feet[robot::index(side)].sensor_link].name);
  }

  // MuJoCo's reading of the URDF.
  const MjModelPtr m0 = compile_mujoco_text(mujoco_urdf(urdf_text, model, bare), model.source);
  w.m = m0.get();
  const double mass = model.total_mass();
  if (std::abs(mj_getTotalmass(m0.get()) - mass) > 1e-9 * mass)
    throw InputError(model.source + ": MuJoCo reads a total mass of " + format_number(mj_getTotalmass(m0.get())) +
                     " kg where gaitkit reads " + format_number(mass) + " kg");
  w.children.resize(m0->nbody);
  for (int b = 1; b < m0->nbody; ++b) w.children[m0->body_parentid[b]].push_back(b);

  TiXmlDocument doc;
  doc.InsertEndChild(TiXmlComment(header_comment(model, robot, opt).c_str()));
  TiXmlElement* mj = add(&doc, "mujoco", {{"model", robot.name.empty() ? "robot" : robot.name}});
  preamble(mj, robot, opt);
  TiXmlElement* world = add(mj, "worldbody");
  add(world, "geom",
      {{"name", "floor"}, {"type", "plane"}, {"size", "50 50 0.1"}, {"contype", "1"}, {"conaffinity", "0"}});
  for (int c : w.children[0]) w.body(world, c);
  const std::vector<double> ctrl = actuators(mj, w);
  sensors(mj);

  // The keyframe: qpos0 of the compiled model (the posture, see the header) and its ctrl.
  const MjModelPtr m1 = compile_mujoco_text(print(doc), model.source + " (MJCF)");
  TiXmlElement* key = add(add(mj, "keyframe"), "key", {{"name", "init"}, {"qpos", nums(m1->qpos0, m1->nq)}});
  if (!ctrl.empty()) key->SetAttribute("ctrl", nums(ctrl.data(), static_cast<int>(ctrl.size())));
  const std::string out = print(doc);
  check(out, model, robot);
  return out;
}

}  // namespace gaitkit::sim
