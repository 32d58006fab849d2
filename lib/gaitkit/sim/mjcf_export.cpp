#include "gaitkit/sim/mjcf_export.h"

#include <fnmatch.h>

#include <mujoco/mujoco.h>
#include <tinyxml.h>  // TinyXML v1, the XML library of bookworm's urdfdom (see robot/sole.cpp)

#include <algorithm>
#include <cmath>
#include <iomanip>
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

// The URDF as MuJoCo reads it: materials, transmissions, gazebo and sensor blocks, visuals
// and the collisions MuJoCo cannot take (meshes: MuJoCo 2.2.2 rejects .dae, and they are often
// not shipped) removed; the links that lost a mesh collision are added to `meshed`.
std::string mujoco_urdf(const std::string& text, const robot::Model& model, std::set<std::string>& meshed) {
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
      for (TiXmlNode* c = e->FirstChild(); c;) {
        TiXmlNode* next_c = c->NextSibling();
        const TiXmlElement* ce = c->ToElement();
        const std::string v = ce ? ce->Value() : "";
        const bool unusable = v == "collision" && !simple_shape(ce);
        if (unusable && name) meshed.insert(name);
        if (v == "visual" || unusable) e->RemoveChild(c);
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

// --- 3. The legs' collisions ------------------------------------------------------------

// contype / conaffinity bits: the world (floor, terrain), the right leg, the left leg. A pair of
// geoms collides when the contype of either has a bit of the other's conaffinity.
constexpr int kWorldBit = 1;
constexpr std::array<int, 2> kLegBit{2, 4};  // by robot::index(Side)

// Where a link is in the legs: side -1 for the rest of the body (pelvis, torso, arms, head).
struct LegPart {
  int side = -1;
  bool foot = false;  ///< the foot link or a link of its subtree (the F/T sensor link)
};

int parent_link(const robot::Model& model, int link) {
  const int j = model.links[link].parent_joint;
  return j < 0 ? -1 : model.joints[j].parent;
}

// Each leg: the links from the foot up to, not including, the feet's lowest common ancestor
// (the pelvis); the foot: the foot link and its subtree.
std::vector<LegPart> leg_parts(const robot::Model& model, const std::array<FootParts, 2>& feet) {
  const int r = feet[0].foot_link, l = feet[1].foot_link;
  if (model.is_ancestor_or_self(r, l) || model.is_ancestor_or_self(l, r))
    throw InputError(model.source + ": --mjcf: foot link '" + model.links[r].name + "' and foot link '" +
                     model.links[l].name + "' are on one chain: no two legs");
  int pelvis = l;
  while (!model.is_ancestor_or_self(pelvis, r)) pelvis = parent_link(model, pelvis);
  std::vector<LegPart> part(model.links.size());
  for (int side = 0; side < 2; ++side) {
    const int foot = feet[std::size_t(side)].foot_link;
    for (int k = parent_link(model, foot); k != pelvis; k = parent_link(model, k)) part[std::size_t(k)] = {side, false};
    for (std::size_t k = 0; k < model.links.size(); ++k)
      if (model.is_ancestor_or_self(foot, int(k))) part[k] = {side, true};
  }
  return part;
}

// --- 4. The MJCF -------------------------------------------------------------------------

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
  std::vector<LegPart> part;               // by link (leg_parts)
  std::set<std::string> meshed;            // links whose collision MuJoCo could not take (mujoco_urdf)
  std::vector<std::string> capsules, boxes;  // leg links given an approximation, for the header comment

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
    const int link = model.find_link(name);
    bool shaped = false;
    for (int g = 0; g < m->ngeom; ++g)
      if (m->geom_bodyid[g] == b) shaped |= geom(e, g, link);
    if (!shaped && link >= 0 && meshed.count(name) && part[std::size_t(link)].side >= 0) approximate(e, b, link);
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

  // The URDF's box, cylinder or sphere collision g (false for another kind, not written).
  bool geom(TiXmlElement* body, int g, int link) {
    static const std::map<int, std::pair<const char*, int>> kTypes{{mjGEOM_BOX, {"box", 3}},
                                                                   {mjGEOM_CYLINDER, {"cylinder", 2}},
                                                                   {mjGEOM_SPHERE, {"sphere", 1}},
                                                                   {mjGEOM_CAPSULE, {"capsule", 2}},
                                                                   {mjGEOM_ELLIPSOID, {"ellipsoid", 3}}};
    const auto t = kTypes.find(m->geom_type[g]);
    if (t == kTypes.end()) return false;
    leg_bits(add(body, "geom",
                 {{"type", t->second.first},
                  {"size", nums(m->geom_size + 3 * g, t->second.second)},
                  {"pos", nums(m->geom_pos + 3 * g, 3)},
                  {"quat", nums(m->geom_quat + 4 * g, 4)}}),
             link);
    return true;
  }

  // A leg geom collides with the other leg's; one of a foot with nothing else (the soles
  // touch the world), one of the thighs and shanks with the world too.
  void leg_bits(TiXmlElement* g, int link) const {
    const LegPart p = link >= 0 ? part[std::size_t(link)] : LegPart{};
    if (p.side < 0) return;  // the defaults: the world only
    const int other = kLegBit[std::size_t(1 - p.side)];
    g->SetAttribute("contype", kLegBit[std::size_t(p.side)]);
    g->SetAttribute("conaffinity", p.foot ? other : kWorldBit | other);
  }

  // A leg link whose collision is a mesh: the foot link a box of the sole rectangle from the
  // sole up to the ankle; a link between two leg joints (thigh, shank) a capsule from its
  // origin to the next leg joint, of radius sqrt(I / m), I the link's inertia about that
  // segment's direction through its COM: the thin-walled tube of that mass and inertia, the
  // least radius that holds them (mass within r of the axis gives I <= m r^2), so the
  // approximation does not make the legs thicker than the inertia says they are (the solid
  // cylinder's sqrt(2 I / m), 0.077 m on JVRC-1's shank, made its knees touch on
  // data/plans/turning.json). Nothing on a link whose next joint is within that radius of its
  // origin (the hip and ankle housings, covered by the thigh's and shank's ends) or that has
  // no mass.
  void approximate(TiXmlElement* body, int b, int link) {
    const LegPart p = part[std::size_t(link)];
    const std::string name = model.links[std::size_t(link)].name;
    if (p.foot) {
      if (link != feet[std::size_t(p.side)].foot_link) return;
      const robot::Foot& f = robot.foot(robot::kSides[std::size_t(p.side)]);
      const Eigen::Isometry3d sole = f.sole_in_link();
      const double h = std::max(f.ankle_height(), opt.sole_thickness);
      leg_bits(add(body, "geom",
                   {{"type", "box"},
                    {"size", nums(Eigen::Vector3d(f.length / 2, f.width / 2, h / 2))},
                    {"pos", nums(sole * Eigen::Vector3d(f.center.x(), f.center.y(), h / 2))},
                    {"quat", quat_text(Eigen::Quaterniond(sole.linear()))}}),
               link);
      boxes.push_back(name);
      return;
    }
    const int foot = feet[std::size_t(p.side)].foot_link;
    for (int j : model.links[std::size_t(link)].child_joints) {
      if (!model.is_ancestor_or_self(model.joints[std::size_t(j)].child, foot)) continue;
      const Eigen::Vector3d end = model.joints[std::size_t(j)].origin.translation();
      const double mass = m->body_mass[b];
      if (!(mass > 0) || end.norm() == 0) return;
      const Eigen::Matrix3d R = quat(m->body_iquat + 4 * b).toRotationMatrix();
      const Eigen::Matrix3d inertia = R * vec3(m->body_inertia + 3 * b).asDiagonal() * R.transpose();
      const Eigen::Vector3d u = end.normalized();
      const double r = std::sqrt(u.dot(inertia * u) / mass);
      if (!(r > 0) || end.norm() <= r) return;
      const double fromto[6] = {0, 0, 0, end.x(), end.y(), end.z()};
      leg_bits(add(body, "geom", {{"type", "capsule"}, {"size", format_number(r)}, {"fromto", nums(fromto, 6)}}), link);
      std::ostringstream c;
      c << name << " (r " << std::setprecision(3) << r << " m)";
      capsules.push_back(c.str());
      return;
    }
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

// `text` as the body of an XML comment: no "--" inside and no "-" at the end (XML 1.0, 2.5;
// MuJoCo's parser accepts both, standard parsers such as expat and libxml2 do not).
std::string comment_text(const std::string& text) {
  std::string out;
  for (char ch : text) {
    if (ch == '-' && !out.empty() && out.back() == '-') out += ' ';
    out += ch;
  }
  if (!out.empty() && out.back() == '-') out += ' ';
  return out;
}

// The items, comma-separated, three to a line of the comment after the first.
std::string joined(const std::vector<std::string>& items, const std::string& none) {
  std::string s;
  for (std::size_t i = 0; i < items.size(); ++i) s += (i == 0 ? "" : i % 3 ? ", " : ",\n      ") + items[i];
  return s.empty() ? none : s;
}

// Leg geoms of opposite legs that touch at the posture, as body pairs (excluded: a contact
// there would be a permanent self-contact, not a fall).
using BodyPairs = std::vector<std::pair<std::string, std::string>>;

std::string header_comment(const robot::Model& model, const robot::Robot& robot, const MjcfOptions& opt,
                           const Writer& w, const BodyPairs& excluded) {
  std::vector<std::string> pairs;
  for (const auto& [a, b] : excluded) pairs.push_back(a + " with " + b);
  std::ostringstream c;
  const auto& R = robot.foot(Side::Right);
  const auto& L = robot.foot(Side::Left);
  c << "\n  MuJoCo model of '" << robot.name << "' (" << robot::base_name(model.source) << ") for the gaitkit MuJoCo plant.\n"
    << "  Generated by gaitkit " << gaitkit_version() << ", gait-robot describe with its mjcf option; the command is\n"
    << "  in <custom><text name=\"gaitkit_command\"> below (an XML comment cannot hold two hyphens in a row).\n"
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
    << "  - collisions (contype / conaffinity): world geoms (floor, terrain) 1 / 0; the soles and the torso, arm\n"
    << "    and head geoms (the URDF's box/cylinder/sphere collisions) 0 / 1: the world only. Each leg (the links\n"
    << "    from the foot up to the pelvis) has its own bit, right 2, left 4: its thigh and shank geoms 2 / 5 and\n"
    << "    4 / 3 (the world and the other leg), its foot geoms (the foot link's collision, not the sole) 2 / 4 and\n"
    << "    4 / 2 (the other leg only). So the legs collide with each other and never with their own leg (parent,\n"
    << "    child or any other link of it), the torso or the arms. Excluded pairs of opposite leg bodies (touching\n"
    << "    at the posture): " << joined(pairs, "none") << ".\n"
    << "    A contact of a non-sole geom with the world is a fall (body-contact), one between the legs too\n"
    << "    (self-contact; sim::MujocoPlant::fallen).\n"
    << "  - leg geoms approximated (the link's URDF collision is a mesh, which MuJoCo 2.2.2 cannot read or which\n"
    << "    is not shipped): capsules from the link origin to the next leg joint, radius sqrt(I / m) of the\n"
    << "    link's mass m and inertia I about that segment (the thin-walled tube: the least radius that holds\n"
    << "    them):\n      " << joined(w.capsules, "none") << ";\n"
    << "    boxes of the sole rectangle from the sole up to the ankle: " << joined(w.boxes, "none") << ".\n"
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
  return comment_text(c.str());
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
           {}, model.find_link(robot.imu->name), {}, {}, {}, {}, {}};
  const std::vector<Eigen::Isometry3d> T = robot::forward_kinematics(model, w.q);
  for (Side side : robot::kSides) w.feet[robot::index(side)] = foot_parts(model, robot, side, T);
  w.part = leg_parts(model, w.feet);

  // MuJoCo's reading of the URDF.
  const MjModelPtr m0 = compile_mujoco_text(mujoco_urdf(urdf_text, model, w.meshed), model.source);
  w.m = m0.get();
  const double mass = model.total_mass();
  if (std::abs(mj_getTotalmass(m0.get()) - mass) > 1e-9 * mass)
    throw InputError(model.source + ": MuJoCo reads a total mass of " + format_number(mj_getTotalmass(m0.get())) +
                     " kg where gaitkit reads " + format_number(mass) + " kg");
  w.children.resize(m0->nbody);
  for (int b = 1; b < m0->nbody; ++b) w.children[m0->body_parentid[b]].push_back(b);

  TiXmlDocument doc;
  TiXmlElement* mj = add(&doc, "mujoco", {{"model", robot.name.empty() ? "robot" : robot.name}});
  preamble(mj, robot, opt);
  TiXmlElement* world = add(mj, "worldbody");
  add(world, "geom",
      {{"name", "floor"}, {"type", "plane"}, {"size", "50 50 0.1"}, {"contype", "1"}, {"conaffinity", "0"}});
  for (int c : w.children[0]) w.body(world, c);
  const std::vector<double> ctrl = actuators(mj, w);
  sensors(mj);

  // The compiled model at qpos0 (the posture, see the header): the keyframe, and the pairs of
  // robot bodies whose geoms touch there (only opposite legs can), excluded.
  const MjModelPtr m1 = compile_mujoco_text(print(doc), model.source + " (MJCF)");
  const MjDataPtr d1(mj_makeData(m1.get()));
  if (!d1) throw std::runtime_error(model.source + ": MuJoCo: cannot allocate mjData");
  mj_forward(m1.get(), d1.get());
  BodyPairs excluded;
  for (int c = 0; c < d1->ncon; ++c) {
    const int b1 = m1->geom_bodyid[d1->contact[c].geom1], b2 = m1->geom_bodyid[d1->contact[c].geom2];
    const char* n1 = mj_id2name(m1.get(), mjOBJ_BODY, std::min(b1, b2));
    const char* n2 = mj_id2name(m1.get(), mjOBJ_BODY, std::max(b1, b2));
    if (b1 == 0 || b2 == 0 || !n1 || !n2) continue;  // the URDF's links are named
    const std::pair<std::string, std::string> p{n1, n2};
    if (std::find(excluded.begin(), excluded.end(), p) == excluded.end()) excluded.push_back(p);
  }
  if (!excluded.empty()) {
    TiXmlElement* contact = mj->InsertAfterChild(world, TiXmlElement("contact"))->ToElement();
    for (const auto& [a, b] : excluded) add(contact, "exclude", {{"body1", a}, {"body2", b}});
  }
  doc.InsertBeforeChild(mj, TiXmlComment(header_comment(model, robot, opt, w, excluded).c_str()));
  TiXmlElement* key = add(add(mj, "keyframe"), "key", {{"name", "init"}, {"qpos", nums(m1->qpos0, m1->nq)}});
  if (!ctrl.empty()) key->SetAttribute("ctrl", nums(ctrl.data(), static_cast<int>(ctrl.size())));
  const std::string out = print(doc);
  check(out, model, robot);
  return out;
}

}  // namespace gaitkit::sim
