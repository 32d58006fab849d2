// gait-robot and lib/gaitkit/robot: URDF mass/COM/frames, soles, leveling, documents.
//
// The reference numbers here are computed independently of the library: by hand for a
// tiny biped written in the test, and for the project URDF and JVRC-1 by a small URDF
// reader and forward kinematics of the test's own (string scanning, explicit rotation
// matrices, Rodrigues' formula), not by urdfdom or lib/gaitkit/robot.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <charconv>
#include <cmath>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "gaitkit/io/json.h"
#include "gaitkit/robot/describe.h"
#include "gaitkit/robot/kinematics.h"
#include "gaitkit/robot/posture_json.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/robot/urdf.h"
#include "support/test_support.h"

using namespace gaitkit;
using namespace gaitkit::robot;
namespace fs = std::filesystem;
using gaitkit::test::read_file;
using gaitkit::test::run;
using gaitkit::test::TempDir;
using gaitkit::test::tool;
using gaitkit::test::write_file;

namespace {

// ------------------------------------------------------------------------------------
// The test's own URDF reader and forward kinematics.

struct TLink {
  double mass = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
};
struct TJoint {
  std::string name, type, parent, child;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), rpy = Eigen::Vector3d::Zero(), axis = Eigen::Vector3d::UnitX();
};
struct TUrdf {
  std::map<std::string, TLink> links;
  std::vector<TJoint> joints;
};

std::string attr(const std::string& tag, const std::string& name) {
  const std::regex re("\\s" + name + "=\"([^\"]*)\"");
  std::smatch m;
  return std::regex_search(tag, m, re) ? m[1].str() : std::string();
}

Eigen::Vector3d triple(const std::string& s) {
  std::istringstream ss(s);
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  ss >> v.x() >> v.y() >> v.z();
  return v;
}

// Opening tag "<name ...>" starting at or after `from` inside [from, end); returns the tag text.
std::string find_tag(const std::string& text, const std::string& name, std::size_t from, std::size_t end,
                     std::size_t* at = nullptr) {
  for (std::size_t p = text.find("<" + name, from); p != std::string::npos && p < end;
       p = text.find("<" + name, p + 1)) {
    const char next = text[p + 1 + name.size()];
    if (next != ' ' && next != '>' && next != '/' && next != '\n' && next != '\t') continue;
    if (at) *at = p;
    return text.substr(p, text.find('>', p) - p + 1);
  }
  return {};
}

TUrdf read_urdf_text(std::string text) {
  // drop comments
  for (std::size_t p; (p = text.find("<!--")) != std::string::npos;) text.erase(p, text.find("-->", p) + 3 - p);
  TUrdf u;
  std::size_t pos = 0, at = 0;
  for (std::string tag; !(tag = find_tag(text, "link", pos, text.size(), &at)).empty();) {
    const std::string name = attr(tag, "name");
    TLink l;
    std::size_t body_end = at + tag.size();
    if (tag[tag.size() - 2] != '/') {
      body_end = text.find("</link>", at);
      const std::size_t in = text.find("<inertial", at);
      if (in != std::string::npos && in < body_end) {
        const std::size_t in_end = text.find("</inertial>", in);
        const std::string origin = find_tag(text, "origin", in, in_end);
        if (!origin.empty()) l.com = triple(attr(origin, "xyz"));
        l.mass = std::stod(attr(find_tag(text, "mass", in, in_end), "value"));
      }
    }
    u.links[name] = l;
    pos = body_end;
  }
  pos = 0;
  for (std::string tag; !(tag = find_tag(text, "joint", pos, text.size(), &at)).empty();) {
    const std::size_t end = text.find("</joint>", at);
    TJoint j;
    j.name = attr(tag, "name");
    j.type = attr(tag, "type");
    j.parent = attr(find_tag(text, "parent", at, end), "link");
    j.child = attr(find_tag(text, "child", at, end), "link");
    const std::string origin = find_tag(text, "origin", at, end);
    if (!origin.empty()) {
      j.xyz = triple(attr(origin, "xyz"));
      j.rpy = triple(attr(origin, "rpy"));
    }
    const std::string axis = find_tag(text, "axis", at, end);
    if (!axis.empty()) j.axis = triple(attr(axis, "xyz")).normalized();
    u.joints.push_back(j);
    pos = end;
  }
  return u;
}

Eigen::Matrix3d rot_x(double a) {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return r;
}
Eigen::Matrix3d rot_y(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return r;
}
Eigen::Matrix3d rot_z(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return r;
}
Eigen::Matrix3d rpy_matrix(const Eigen::Vector3d& rpy) { return rot_z(rpy.z()) * rot_y(rpy.y()) * rot_x(rpy.x()); }

// Rodrigues: rotation by `angle` about the unit vector k.
Eigen::Matrix3d rodrigues(const Eigen::Vector3d& k, double angle) {
  Eigen::Matrix3d K;
  K << 0, -k.z(), k.y(), k.z(), 0, -k.x(), -k.y(), k.x(), 0;
  return Eigen::Matrix3d::Identity() + std::sin(angle) * K + (1 - std::cos(angle)) * K * K;
}

struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d operator*(const Eigen::Vector3d& v) const { return R * v + p; }
};

// Link poses relative to the root link at joint values q (missing joints: 0).
std::map<std::string, Pose> test_fk(const TUrdf& u, const std::map<std::string, double>& q) {
  std::map<std::string, Pose> pose;
  std::set<std::string> children;
  for (const auto& j : u.joints) children.insert(j.child);
  for (const auto& [name, l] : u.links)
    if (!children.count(name)) pose[name] = Pose{};
  for (bool progress = true; progress;) {
    progress = false;
    for (const auto& j : u.joints) {
      if (pose.count(j.child) || !pose.count(j.parent)) continue;
      const Pose& P = pose[j.parent];
      Pose c;
      c.R = P.R * rpy_matrix(j.rpy);
      c.p = P * j.xyz;
      const double v = q.count(j.name) ? q.at(j.name) : 0.0;
      if (j.type == "revolute" || j.type == "continuous") c.R = c.R * rodrigues(j.axis, v);
      if (j.type == "prismatic") c.p += c.R * (v * j.axis);
      pose[j.child] = c;
      progress = true;
    }
  }
  return pose;
}

struct TestMass {
  double mass = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
};
TestMass test_mass(const TUrdf& u, const std::map<std::string, Pose>& pose) {
  TestMass t;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (const auto& [name, l] : u.links) {
    t.mass += l.mass;
    moment += l.mass * (pose.at(name) * l.com);
  }
  t.com = moment / t.mass;
  return t;
}

// The leveling of describe.h, written again: mean sole normal to +z, lower sole on z = 0,
// foot-origin midpoint at x = y = 0. sole[i]: sole frame in the root frame; ankle_xy[i]:
// the foot origin in that sole frame. Returns the world transform of the root frame.
Pose test_level(const std::array<Pose, 2>& sole, const std::array<Eigen::Vector2d, 2>& ankle_xy) {
  const Eigen::Vector3d n = (sole[0].R.col(2) + sole[1].R.col(2)).normalized();
  const Eigen::Vector3d c = n.cross(Eigen::Vector3d::UnitZ());
  Pose w;
  if (c.norm() > 0) w.R = rodrigues(c.normalized(), std::atan2(c.norm(), n.z()));
  std::array<Eigen::Vector3d, 2> f;
  for (int i = 0; i < 2; ++i) f[i] = w.R * (sole[i] * Eigen::Vector3d(ankle_xy[i].x(), ankle_xy[i].y(), 0));
  const double z0 = std::min((w.R * sole[0].p).z(), (w.R * sole[1].p).z());
  w.p = Eigen::Vector3d(-(f[0].x() + f[1].x()) / 2, -(f[0].y() + f[1].y()) / 2, -z0);
  return w;
}

Eigen::Vector3d jvec3(const io::Json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }
std::string gait_robot() { return q(tool("gait-robot")); }

fs::path data(const std::string& name) { return test::source_dir() / "data" / "robots" / name; }
fs::path jvrc(const std::string& name) { return test::shared_dir() / "robots" / "jvrc1" / name; }

#define REQUIRE_JVRC()                                                                       \
  do {                                                                                       \
    GAITKIT_REQUIRE_SHARED();                                                                \
    if (!fs::exists(jvrc("jvrc1.urdf")))                                                     \
      GTEST_SKIP() << jvrc("jvrc1.urdf") << " not found: JVRC-1 reference model absent, test skipped"; \
  } while (0)

const char* kHalfSitting =
    R"({"schema": "gaitkit.posture/1", "name": "half-sitting", "joints": {
      "R_HIP_P": -0.38, "R_KNEE": 0.72, "R_ANKLE_P": -0.33,
      "L_HIP_P": -0.38, "L_KNEE": 0.72, "L_ANKLE_P": -0.33}})";

// A tiny biped with a known answer: torso, two one-joint legs with a foot each, a prismatic
// payload and a continuous "head".
const char* kTinyBiped = R"(<robot name="tiny">
  <link name="torso"><inertial><origin xyz="0 0 0.2"/><mass value="10"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="r_leg"><inertial><origin xyz="0 0 -0.25"/><mass value="2"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="l_leg"><inertial><origin xyz="0 0 -0.25"/><mass value="2"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="r_foot"><inertial><origin xyz="0.05 0 -0.05"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="l_foot"><inertial><origin xyz="0.05 0 -0.05"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="payload"><inertial><origin xyz="0.1 0 0"/><mass value="3"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="head"><inertial><origin xyz="0.1 0 0"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="r_ft"/>
  <joint name="r_hip" type="revolute"><parent link="torso"/><child link="r_leg"/>
    <origin xyz="0 -0.1 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="l_hip" type="revolute"><parent link="torso"/><child link="l_leg"/>
    <origin xyz="0 0.1 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="r_ankle" type="revolute"><parent link="r_leg"/><child link="r_foot"/>
    <origin xyz="0 0 -0.5"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="l_ankle" type="revolute"><parent link="l_leg"/><child link="l_foot"/>
    <origin xyz="0 0 -0.5"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="lift" type="prismatic"><parent link="torso"/><child link="payload"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="0" upper="0.2" effort="1" velocity="1"/></joint>
  <joint name="neck" type="continuous"><parent link="torso"/><child link="head"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 0 1"/></joint>
  <joint name="r_ft_joint" type="fixed"><parent link="r_foot"/><child link="r_ft"/>
    <origin xyz="0.02 0 -0.06"/></joint>
</robot>)";

const char* kTinyPosture =
    R"({"schema": "gaitkit.posture/1", "joints": {"r_hip": -0.3, "l_hip": -0.3, "r_ankle": 0.3, "l_ankle": 0.3,
        "lift": 0.05, "neck": 1.5707963267948966}})";

}  // namespace

// ------------------------------------------------------------------------------------
// Hand computation.

TEST(RobotTiny, MassAndComMatchHandComputation) {
  const Model m = parse_urdf(kTinyBiped, "tiny.urdf");
  DescribeOptions o;
  o.posture = posture_from_document(io::parse_document(kTinyPosture, "tiny-posture.json", "posture"));
  o.soles = {parse_sole_spec("r_foot:0,0,-0.1:0.2x0.1"), parse_sole_spec("l_foot:0,0,-0.1:0.2x0.1")};
  o.ft_links = {"r_ft"};
  const Robot r = describe(m, o);

  // By hand: legs pitched by -0.3 (R_y(-0.3) (0,0,-l) = (l sin 0.3, 0, -l cos 0.3)), feet
  // level again (ankle +0.3), payload raised by 0.05, head COM turned by 90 deg to +y.
  const double s = std::sin(0.3), c = std::cos(0.3);
  const double mass = 10 + 2 + 2 + 1 + 1 + 3 + 1;
  const Eigen::Vector3d moment = 10 * Eigen::Vector3d(0, 0, 0.2) + 2 * 2 * Eigen::Vector3d(0.25 * s, 0, -0.25 * c) +
                                 2 * 1 * Eigen::Vector3d(0.5 * s + 0.05, 0, -0.5 * c - 0.05) +
                                 3 * Eigen::Vector3d(0.1, 0, 0.35) + 1 * Eigen::Vector3d(0, 0.1, 0.4);
  // World: soles (0.1 below the ankles at z = -0.5 c) on z = 0, ankles' midpoint at x = y = 0.
  const Eigen::Vector3d world_shift(-0.5 * s, 0, 0.5 * c + 0.1);
  const Eigen::Vector3d com = moment / mass + world_shift;

  EXPECT_NEAR(r.mass, 20.0, 1e-12);
  EXPECT_NEAR((r.com - com).norm(), 0.0, 1e-12) << r.com.transpose() << " vs " << com.transpose();
  EXPECT_NEAR(r.com_height, com.z(), 1e-12);
  EXPECT_NEAR(r.omega, std::sqrt(9.81 / com.z()), 1e-12);
  EXPECT_NEAR(r.leveling->angle, 0.0, 1e-12);
  for (Side side : kSides) {
    const Foot& f = r.foot(side);
    EXPECT_EQ(f.link, side == Side::Right ? "r_foot" : "l_foot");
    EXPECT_NEAR(f.ankle_height(), 0.1, 1e-15);
    EXPECT_NEAR((*f.position - Eigen::Vector3d(0, side == Side::Right ? -0.1 : 0.1, 0)).norm(), 0, 1e-12);
    EXPECT_NEAR(f.bounds_x[0], -0.1, 1e-15);
    EXPECT_NEAR(f.bounds_x[1], 0.1, 1e-15);
    EXPECT_NEAR(f.bounds_y[0], -0.05, 1e-15);
    EXPECT_NEAR(f.bounds_y[1], 0.05, 1e-15);
  }
  ASSERT_EQ(r.ft_sensors.size(), 1u);
  EXPECT_EQ(r.ft_sensors[0].foot, Side::Right);
  EXPECT_EQ(r.ft_sensors[0].parent, "r_foot");
  EXPECT_NEAR(r.ft_sensors[0].height, 0.04, 1e-12);  // 0.06 below the ankle, sole 0.1 below it
  EXPECT_NEAR((*r.ft_sensors[0].offset - Eigen::Vector3d(0.02, 0, 0.04)).norm(), 0, 1e-12);
  EXPECT_FALSE(r.imu.has_value());

  // The same through the kinematics layer: COM relative to the torso frame.
  const auto T = forward_kinematics(m, joint_values(m, o.posture));
  EXPECT_NEAR((mass_properties(m, T).com - moment / mass).norm(), 0, 1e-12);
}

TEST(RobotTiny, TiltedSolesAreLeveledAndReported) {
  // Ankles at +0.31 instead of +0.3: both soles pitched by 0.01 rad, as JVRC-1's half-sitting.
  const Model m = parse_urdf(kTinyBiped, "tiny.urdf");
  DescribeOptions o;
  o.posture.joints = {{"r_hip", -0.3}, {"l_hip", -0.3}, {"r_ankle", 0.31}, {"l_ankle", 0.31}};
  o.soles = {parse_sole_spec("r_foot:0,0,-0.1:0.2x0.1"), parse_sole_spec("l_foot:0,0,-0.1:0.2x0.1")};
  const Robot r = describe(m, o);
  EXPECT_NEAR(r.leveling->angle, 0.01, 1e-12);
  EXPECT_NEAR((r.leveling->axis - Eigen::Vector3d(0, -1, 0)).norm(), 0, 1e-12);
  for (Side s : kSides) {
    EXPECT_NEAR(r.leveling->sole_tilt[index(s)], 0, 1e-12);
    EXPECT_NEAR(r.leveling->sole_z[index(s)], 0, 1e-12);
  }
  // Independent leveling of the test's FK.
  const TUrdf u = read_urdf_text(kTinyBiped);
  auto pose = test_fk(u, o.posture.joints);
  std::array<Pose, 2> sole;
  for (int i = 0; i < 2; ++i) {
    sole[i] = pose[i == 0 ? "r_foot" : "l_foot"];
    sole[i].p = sole[i] * Eigen::Vector3d(0, 0, -0.1);
  }
  const Pose w = test_level(sole, {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()});
  const Eigen::Vector3d com = w * test_mass(u, pose).com;
  EXPECT_NEAR((r.com - com).norm(), 0, 1e-12);
}

TEST(RobotKinematics, MimicJointsFollowTheirMaster) {
  const char* urdf = R"(<robot name="m">
    <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
    <link name="b"><inertial><origin xyz="1 0 0"/><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
    <link name="c"><inertial><origin xyz="1 0 0"/><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
    <joint name="j1" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
    <joint name="j2" type="continuous"><parent link="a"/><child link="c"/><axis xyz="0 0 1"/>
      <mimic joint="j1" multiplier="-2" offset="0.1"/></joint></robot>)";
  const Model m = parse_urdf(urdf, "m.urdf");
  Posture p;
  p.joints = {{"j1", 0.3}};
  const JointValues qv = joint_values(m, p);
  EXPECT_NEAR(qv[m.find_joint("j2")], -2 * 0.3 + 0.1, 1e-15);
  p.joints = {{"j1", 0.3}, {"j2", 0.0}};
  try {
    joint_values(m, p);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "<posture>: /joints/j2: joint 'j2' mimics 'j1' and must be -0.5, got 0");
  }
}

TEST(RobotKinematics, RpyRoundTrip) {
  for (const Eigen::Vector3d rpy : {Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(-2.0, 1.2, 3.0),
                                    Eigen::Vector3d(0, 0, 0)}) {
    const Eigen::Matrix3d R = pose_from_xyz_rpy(Eigen::Vector3d::Zero(), rpy).linear();
    EXPECT_NEAR((R - rpy_matrix(rpy)).norm(), 0, 1e-15);
    EXPECT_NEAR((rpy_from_rotation(R) - rpy).norm(), 0, 1e-12);
  }
}

// ------------------------------------------------------------------------------------
// The project's URDF.

TEST(RobotData, ProjectUrdfMassIsTheSumOfItsMassTags) {
  const std::string text = read_file(data("hrp2class.urdf"));
  const std::regex mass_re("<mass\\s+value=\"([^\"]+)\"");
  double sum = 0;
  int n = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), mass_re); it != std::sregex_iterator(); ++it, ++n)
    sum += std::stod((*it)[1].str());
  EXPECT_GT(n, 30);
  EXPECT_NEAR(sum, 58.0, 1e-9);
  const Model m = load_urdf(data("hrp2class.urdf").string());
  EXPECT_NEAR(m.total_mass(), sum, 1e-12);
  EXPECT_NEAR(load_robot(data("robot.json").string()).mass, sum, 1e-12);
  // HRP-2's 30 degrees of freedom: 12 leg, 2 chest, 2 neck, 12 arm joints, 2 grippers.
  int movable = 0;
  for (const Joint& j : m.joints) movable += j.movable();
  EXPECT_EQ(movable, 30);
}

TEST(RobotData, ProjectComMatchesTheTestsOwnKinematics) {
  const TUrdf u = read_urdf_text(read_file(data("hrp2class.urdf")));
  const Posture posture = load_posture(data("hrp2class-walk-posture.json").string());
  auto pose = test_fk(u, posture.joints);
  const TestMass tm = test_mass(u, pose);
  // Soles: bottom faces of the foot boxes, 0.105 m below the ankles; foot origin under the ankle.
  std::array<Pose, 2> sole;
  for (int i = 0; i < 2; ++i) {
    sole[i] = pose[i == 0 ? "r_foot" : "l_foot"];
    sole[i].p = sole[i] * Eigen::Vector3d(0.01, i == 0 ? -0.005 : 0.005, -0.105);
  }
  const Pose w = test_level(sole, {Eigen::Vector2d(-0.01, 0.005), Eigen::Vector2d(-0.01, -0.005)});
  const Eigen::Vector3d com = w * tm.com;

  const Robot r = load_robot(data("robot.json").string());
  EXPECT_NEAR(tm.mass, r.mass, 1e-12);
  EXPECT_NEAR((r.com - com).norm(), 0, 1e-12) << r.com.transpose() << " vs " << com.transpose();
  // The figures the URDF claims (README.md): about 0.81 m, omega about 3.48.
  EXPECT_NEAR(r.com_height, 0.8104, 1e-4);
  EXPECT_NEAR(r.omega, std::sqrt(9.81 / r.com_height), 1e-15);
  EXPECT_LT(std::abs(r.com.x()), 0.01);
  EXPECT_LT(std::abs(r.com.y()), 1e-12);
  EXPECT_EQ(r.step_cycle, 0.8);

  // Standing straight the head top is 1.54 m above the soles (head box: 0.13 + 0.125 above its frame).
  auto straight = test_fk(u, {});
  const double sole_z = (straight["r_foot"] * Eigen::Vector3d(0, 0, -0.105)).z();
  EXPECT_NEAR((straight["head"] * Eigen::Vector3d(0, 0, 0.255)).z() - sole_z, 1.54, 1e-12);
}

TEST(RobotData, ProjectRobotFeetAndSensors) {
  const Robot r = load_robot(data("robot.json").string());
  EXPECT_EQ(r.name, "hrp2class");
  for (Side s : kSides) {
    const Foot& f = r.foot(s);
    const double out = s == Side::Right ? -1 : 1;  // outward direction in y
    EXPECT_EQ(f.sole_source, "collision");
    EXPECT_NEAR(f.length, 0.24, 1e-15);
    EXPECT_NEAR(f.width, 0.14, 1e-15);
    EXPECT_NEAR(f.ankle_height(), 0.105, 1e-15);
    EXPECT_NEAR(f.offset.x(), 0.01, 1e-15);
    EXPECT_NEAR(f.offset.y(), 0.005 * out, 1e-15);
    EXPECT_NEAR(f.bounds_x[0], -0.11, 1e-15);
    EXPECT_NEAR(f.bounds_x[1], 0.13, 1e-15);
    EXPECT_NEAR(f.bounds_y[0], s == Side::Right ? -0.075 : -0.065, 1e-15);
    EXPECT_NEAR(f.bounds_y[1], s == Side::Right ? 0.065 : 0.075, 1e-15);
    EXPECT_NEAR((*f.position - Eigen::Vector3d(0, 0.09 * out, 0)).norm(), 0, 1e-12);
    const FtSensor* ft = r.ft_sensor(s);
    ASSERT_NE(ft, nullptr);
    EXPECT_EQ(ft->name, std::string(s == Side::Right ? "r" : "l") + "_foot_ft_sensor");
    EXPECT_NEAR(ft->height, 0.035, 1e-12);
  }
  ASSERT_TRUE(r.imu.has_value());
  EXPECT_EQ(r.imu->name, "imu_link");
  EXPECT_EQ(r.imu->parent, "chest");
}

TEST(RobotData, CommittedRobotJsonIsUpToDate) {
  // The command of data/robots/README.md, run again.
  TempDir tmp;
  const auto res = run(gait_robot() + " describe " + q(data("hrp2class.urdf")) + " --posture " +
                       q(data("hrp2class-walk-posture.json")) +
                       " --foot r_foot --foot l_foot --ft r_foot_ft_sensor --ft l_foot_ft_sensor --step-cycle 0.8 -o " +
                       q(tmp / "robot.json"));
  ASSERT_EQ(res.exit_code, 0) << res.err;
  EXPECT_EQ(io::Json::parse(read_file(tmp / "robot.json")), io::Json::parse(read_file(data("robot.json"))))
      << "data/robots/robot.json is stale: regenerate it with the command in data/robots/README.md";
  // Soles and sensors are found the same way without --foot and --ft (lowest boxes,
  // sensor-named links fixed to the feet).
  const auto autodetect = run(gait_robot() + " describe " + q(data("hrp2class.urdf")) + " --posture " +
                              q(data("hrp2class-walk-posture.json")) + " --step-cycle 0.8");
  ASSERT_EQ(autodetect.exit_code, 0) << autodetect.err;
  io::Json a = io::Json::parse(autodetect.out), b = io::Json::parse(read_file(data("robot.json")));
  a.erase("ft_sensors");  // same sensors, in link-name order (l_ before r_)
  b.erase("ft_sensors");
  EXPECT_EQ(a, b);
}

TEST(RobotData, CheckAcceptsTheProjectRobot) {
  const auto res = run(gait_robot() + " check " + q(data("robot.json")));
  EXPECT_EQ(res.exit_code, 0) << res.err;
  EXPECT_NE(res.out.find(": ok: gaitkit.robot/1 hrp2class, mass 58 kg"), std::string::npos) << res.out;
  // From standard input too.
  const auto piped = run(gait_robot() + " check -", read_file(data("robot.json")));
  EXPECT_EQ(piped.exit_code, 0) << piped.err;
  EXPECT_EQ(piped.out.rfind("<stdin>: ok", 0), 0u) << piped.out;
}

// ------------------------------------------------------------------------------------
// JVRC-1 (../shared/robots/jvrc1, read-only external data).

TEST(RobotJvrc, MassSolesSensorsAndComAtHalfSitting) {
  REQUIRE_JVRC();
  TempDir tmp;
  write_file(tmp / "half-sitting.json", kHalfSitting);
  const auto res = run(gait_robot() + " describe " + q(jvrc("jvrc1.urdf")) + " --posture " + q(tmp / "half-sitting.json") +
                       " --sole-file " + q(jvrc("R_ANKLE_P_S.rsdf")) + " --sole-file " + q(jvrc("L_ANKLE_P_S.rsdf")) +
                       " --ft rfsensor --ft lfsensor -o " + q(tmp / "jvrc1.json"));
  ASSERT_EQ(res.exit_code, 0) << res.err;
  EXPECT_EQ(res.err, "");  // the soles end up coplanar: no leveling note
  const Robot r = load_robot((tmp / "jvrc1.json").string());

  // README facts.
  const Model m = load_urdf(jvrc("jvrc1.urdf").string());
  EXPECT_EQ(m.links.size(), 60u);
  EXPECT_NEAR(r.mass, 62.4, 1e-9);
  EXPECT_EQ(r.name, "jvrc1");
  for (Side s : kSides) {
    const Foot& f = r.foot(s);
    EXPECT_EQ(f.link, s == Side::Right ? "R_ANKLE_P_S" : "L_ANKLE_P_S");
    EXPECT_NEAR(f.length, 0.20, 1e-15);
    EXPECT_NEAR(f.width, 0.08, 1e-15);
    EXPECT_NEAR((f.sole_xyz - Eigen::Vector3d(0.030310330912470818, -0.001216750591993332, -0.10773589462041855)).norm(),
                0, 1e-15);
    EXPECT_NEAR(f.ankle_height(), 0.10773589462041855, 1e-15);
    EXPECT_NEAR(f.bounds_x[0], 0.030310330912470818 - 0.1, 1e-15);
    EXPECT_NEAR(f.bounds_x[1], 0.030310330912470818 + 0.1, 1e-15);
    EXPECT_NEAR(f.bounds_y[0], -0.001216750591993332 - 0.04, 1e-15);
    EXPECT_NEAR(f.bounds_y[1], -0.001216750591993332 + 0.04, 1e-15);
    const FtSensor* ft = r.ft_sensor(s);
    ASSERT_NE(ft, nullptr);
    EXPECT_EQ(ft->name, s == Side::Right ? "rfsensor" : "lfsensor");
    EXPECT_EQ(ft->parent, f.link);
    EXPECT_NEAR(ft->height, 0.10773589462041855, 1e-12);  // the sensor frames are on the ankle
  }
  ASSERT_TRUE(r.imu.has_value());
  EXPECT_EQ(r.imu->name, "gsensor");
  // Leveling: the pitches sum to 0.01 rad, undone by a rotation of 0.01 rad about -y.
  EXPECT_NEAR(r.leveling->angle, 0.01, 1e-12);
  EXPECT_NEAR((r.leveling->axis - Eigen::Vector3d(0, -1, 0)).norm(), 0, 1e-9);
  for (Side s : kSides) EXPECT_NEAR(r.leveling->sole_tilt[index(s)], 0, 1e-12);

  // Plausible: the COM of a 1.7 m humanoid in half-sitting, above the support region.
  EXPECT_GT(r.com_height, 0.75);
  EXPECT_LT(r.com_height, 0.95);
  EXPECT_GT(r.com.x(), r.foot(Side::Right).bounds_x[0]);
  EXPECT_LT(r.com.x(), r.foot(Side::Right).bounds_x[1]);
  EXPECT_NEAR(r.com.y(), 0, 1e-9);

  // Equal to the test's own computation: its URDF reader and FK, the sole origins of the
  // rsdf files read with a regex, the leveling written again.
  const TUrdf u = read_urdf_text(read_file(jvrc("jvrc1.urdf")));
  ASSERT_EQ(u.links.size(), 60u);
  const Posture hs = posture_from_document(io::parse_document(kHalfSitting, "hs", "posture"));
  auto pose = test_fk(u, hs.joints);
  const TestMass tm = test_mass(u, pose);
  EXPECT_NEAR(tm.mass, 62.4, 1e-9);
  std::array<Pose, 2> sole;
  std::array<Eigen::Vector2d, 2> ankle_xy;
  for (int i = 0; i < 2; ++i) {
    const std::string rsdf = read_file(jvrc(i == 0 ? "R_ANKLE_P_S.rsdf" : "L_ANKLE_P_S.rsdf"));
    std::smatch mt;
    ASSERT_TRUE(std::regex_search(rsdf, mt, std::regex("xyz=\"([^\"]+)\"")));
    const Eigen::Vector3d o = triple(mt[1].str());
    sole[i] = pose[i == 0 ? "R_ANKLE_P_S" : "L_ANKLE_P_S"];
    sole[i].p = sole[i] * o;
    ankle_xy[i] = -o.head<2>();  // sole frame not rotated in the link: the ankle is at -o
  }
  const Pose w = test_level(sole, ankle_xy);
  const Eigen::Vector3d com = w * tm.com;
  EXPECT_NEAR((r.com - com).norm(), 0, 1e-12) << r.com.transpose() << " vs " << com.transpose();
  EXPECT_NEAR(r.com_height, com.z(), 1e-12);
  for (int i = 0; i < 2; ++i) {
    const std::string name = i == 0 ? "rfsensor" : "lfsensor";
    const FtSensor* ft = r.ft_sensor(i == 0 ? Side::Right : Side::Left);
    EXPECT_NEAR((*ft->position - w * pose[name].p).norm(), 0, 1e-12);
  }
}

TEST(RobotJvrc, ZeroPostureSolesAlreadyLevel) {
  REQUIRE_JVRC();
  const Model m = load_urdf(jvrc("jvrc1.urdf").string());
  DescribeOptions o;
  o.soles = {load_sole_file(jvrc("R_ANKLE_P_S.rsdf").string()), load_sole_file(jvrc("L_ANKLE_P_S.rsdf").string())};
  const Robot r = describe(m, o);
  EXPECT_NEAR(r.leveling->angle, 0, 1e-15);
  EXPECT_EQ(r.foot(Side::Left).sole_source, "rsdf:L_ANKLE_P_S.rsdf#LeftFoot");
  // Without --ft, the sensor frames fixed to the feet are found by name.
  ASSERT_EQ(r.ft_sensors.size(), 2u);
  EXPECT_NE(r.ft_sensor(Side::Right), nullptr);
  EXPECT_EQ(r.ft_sensor(Side::Right)->name, "rfsensor");
  EXPECT_EQ(r.ft_sensor(Side::Left)->name, "lfsensor");
}

// ------------------------------------------------------------------------------------
// Errors: exact one-line messages and exit code 2.

class RobotErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    write_file(tmp / "tiny.urdf", kTinyBiped);
    write_file(tmp / "posture.json", kTinyPosture);
  }
  std::string urdf() const { return (tmp / "tiny.urdf").string(); }
  // Runs gait-robot with `args`, expects exit code 2 and exactly `message` on stderr.
  void expect_error(const std::string& args, const std::string& message) {
    const auto res = run(gait_robot() + " " + args);
    EXPECT_EQ(res.exit_code, 2) << args << "\n" << res.err;
    EXPECT_EQ(res.err, "gait-robot: " + message + "\n") << args;
    EXPECT_EQ(res.out, "");
  }
  std::string soles() const { return " --sole r_foot:0,0,-0.1:0.2x0.1 --sole l_foot:0,0,-0.1:0.2x0.1"; }
  TempDir tmp;
};

TEST_F(RobotErrors, MissingLinks) {
  expect_error("describe " + urdf() + " --sole nope:0,0,-0.1:0.2x0.1 --sole l_foot:0,0,-0.1:0.2x0.1",
               urdf() + ": --sole: no link named 'nope'");
  expect_error("describe " + urdf() + soles() + " --ft r_ft --ft nope", urdf() + ": --ft: no link named 'nope'");
  expect_error("describe " + urdf() + " --foot nope --foot l_foot", urdf() + ": --foot: no link named 'nope'");
  expect_error("describe " + urdf() + " --foot r_foot --foot l_foot",
               urdf() + ": --foot: link 'r_foot' has no box collision geometry");
  expect_error("describe " + urdf() + soles() + " --imu nope", urdf() + ": --imu: no link named 'nope'");
  write_file(tmp / "sole.rsdf", R"(<robot><planar_surface name="S" link="missing"><origin xyz="0 0 -0.1"/>
    <points><point xy="-0.1 -0.05"/><point xy="0.1 -0.05"/><point xy="0.1 0.05"/><point xy="-0.1 0.05"/></points>
    </planar_surface></robot>)");
  const std::string rsdf = (tmp / "sole.rsdf").string();
  expect_error("describe " + urdf() + " --sole-file " + rsdf + " --sole l_foot:0,0,-0.1:0.2x0.1",
               rsdf + ": planar_surface 'S': no link named 'missing' in " + urdf());
  expect_error("describe " + urdf(), urdf() +
                                         ": cannot find the soles: no box collision geometry faces down; give --sole, "
                                         "--sole-file or --foot");
  expect_error("describe " + urdf() + " --sole r_foot:0,0,-0.1:0.2x0.1",
               urdf() + ": expected two soles (one per foot), got 1 from --sole, --sole-file and --foot");
}

TEST_F(RobotErrors, PostureNamingUnknownOrFixedJointsOrOutOfLimits) {
  const std::string p = (tmp / "p.json").string();
  write_file(p, R"({"schema": "gaitkit.posture/1", "joints": {"r_hip": 0.1, "bogus": 0.2}})");
  expect_error("describe " + urdf() + " --posture " + p + soles(), p + ": /joints/bogus: no joint named 'bogus' in " + urdf());
  write_file(p, R"({"schema": "gaitkit.posture/1", "joints": {"r_ft_joint": 0.2}})");
  expect_error("describe " + urdf() + " --posture " + p + soles(),
               p + ": /joints/r_ft_joint: joint 'r_ft_joint' is fixed and takes no value");
  write_file(p, R"({"schema": "gaitkit.posture/1", "joints": {"lift": 0.5}})");
  expect_error("describe " + urdf() + " --posture " + p + soles(),
               p + ": /joints/lift: 0.5 is outside the limits [0, 0.2] of joint 'lift'");
  write_file(p, R"({"schema": "gaitkit.posture/1", "joints": {"lift": "high"}})");
  expect_error("describe " + urdf() + " --posture " + p + soles(), p + ": /joints/lift: expected number");
  write_file(p, R"({"schema": "gaitkit.posture/1"})");
  expect_error("describe " + urdf() + " --posture " + p + soles(), p + ": /: missing required field \"joints\"");
}

TEST_F(RobotErrors, MalformedUrdfGivesUrdfdomsMessage) {
  const std::string bad = (tmp / "bad.urdf").string();
  write_file(bad, "<robot name=\"x\"><link name=\"a\"/>");
  expect_error("describe " + bad + soles(), bad + ": malformed URDF: Error reading Element value.");  // TinyXML's
  write_file(bad, "<robot name=\"x\"><link name=\"a\"/><link name=\"b\"/></robot>");
  expect_error("describe " + bad + soles(), bad + ": malformed URDF: Failed to find root link: Two root links found: [a] and [b]");
  // urdfdom logs this one but would return a model without the inertial: not accepted.
  write_file(bad, "<robot name=\"x\"><link name=\"a\"><inertial><mass value=\"abc\"/></inertial></link></robot>");
  expect_error("describe " + bad + soles(),
               bad + ": malformed URDF: Inertial: mass [abc] is not a float; Could not parse inertial element for Link [a]");
  expect_error("describe " + (tmp / "absent.urdf").string(), (tmp / "absent.urdf").string() + ": cannot open file");
  // Standard input is named <stdin>.
  const auto res = run(gait_robot() + " describe -", "<robot");
  EXPECT_EQ(res.exit_code, 2);
  EXPECT_EQ(res.err.rfind("gait-robot: <stdin>: malformed URDF: ", 0), 0u) << res.err;
}

TEST_F(RobotErrors, ZeroMass) {
  const std::string z = (tmp / "zero.urdf").string();
  write_file(z, R"(<robot name="z"><link name="a"/><link name="b"/>
    <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint></robot>)");
  expect_error("describe " + z, z + ": total mass is zero (no link has an <inertial> with a positive <mass>)");
}

TEST_F(RobotErrors, BadSoleArguments) {
  expect_error("describe " + urdf() + " --sole r_foot:0,0:0.2x0.1 --sole l_foot:0,0,-0.1:0.2x0.1",
               "--sole: sole 'r_foot:0,0:0.2x0.1': expected LINK:x,y,z[:roll,pitch,yaw]:LENGTHxWIDTH (x,y,z: three numbers "
               "separated by commas)");
  expect_error("describe " + urdf() + " --sole r_foot:0,0,-0.1:0.2 --sole l_foot:0,0,-0.1:0.2x0.1",
               "--sole: sole 'r_foot:0,0,-0.1:0.2': expected LINK:x,y,z[:roll,pitch,yaw]:LENGTHxWIDTH (size: LENGTHxWIDTH, "
               "e.g. 0.24x0.14)");
  const std::string rsdf = (tmp / "tri.rsdf").string();
  write_file(rsdf, R"(<robot><planar_surface name="T" link="r_foot">
    <points><point xy="-0.1 -0.05"/><point xy="0.1 -0.05"/><point xy="0 0.05"/><point xy="-0.1 0.05"/></points>
    </planar_surface></robot>)");
  expect_error("describe " + urdf() + " --sole-file " + rsdf + " --sole l_foot:0,0,-0.1:0.2x0.1",
               rsdf + ": planar_surface 'T': the points are not the corners of a rectangle aligned with the surface frame");
  write_file(rsdf, "<robot><planar_surface");
  const auto res = run(gait_robot() + " describe " + urdf() + " --sole-file " + rsdf + " --sole l_foot:0,0,-0.1:0.2x0.1");
  EXPECT_EQ(res.exit_code, 2);
  EXPECT_EQ(res.err.rfind("gait-robot: " + rsdf + ": malformed XML: ", 0), 0u) << res.err;
}

TEST_F(RobotErrors, CheckRejectsInconsistentDocuments) {
  const std::string f = (tmp / "robot.json").string();
  write_file(f, R"({"schema": "gaitkit.robot/1", "com_height": 0.8, "sole": {"length": 0.2, "width": 0.1}})");
  expect_error("check " + f, f + ": /: missing required field \"mass\"");
  write_file(f, R"({"schema": "gaitkit.robot/1", "mass": 0, "com_height": 0.8, "sole": {"length": 0.2, "width": 0.1}})");
  expect_error("check " + f, f + ": /mass: expected a number > 0, got 0");
  write_file(f, R"({"schema": "gaitkit.robot/1", "mass": 50, "com_height": 0.8, "omega": 3.6,
                    "sole": {"length": 0.2, "width": 0.1}})");
  char w[32];
  *std::to_chars(w, w + sizeof w - 1, std::sqrt(9.81 / 0.8)).ptr = 0;
  expect_error("check " + f, f + ": /omega: disagrees with sqrt(gravity / com_height) = " + w);
  write_file(f, R"({"schema": "gaitkit.robot/1", "mass": 50, "com_height": 0.8})");
  expect_error("check " + f, f + ": /: missing required field \"feet\" (or the shorthand \"sole\")");
  write_file(f, R"({"schema": "gaitkit.robot/1", "mass": 50, "com_height": 0.8, "com": [0, 0, 0.7],
                    "sole": {"length": 0.2, "width": 0.1}})");
  expect_error("check " + f, f + ": /com_height: disagrees with com[2] = 0.7");
  write_file(f, R"({"schema": "gaitkit.robot/1", "mass": 50, "com_height": 0.8,
    "feet": {"right": {"sole": {"length": 0.2, "width": 0.1}, "bounds": {"x": [0.1, -0.1], "y": [-0.05, 0.05]}},
             "left": {"sole": {"length": 0.2, "width": 0.1}}}})");
  expect_error("check " + f, f + ": /feet/right/bounds/x: expected [lo, hi] with lo < hi, got [0.1,-0.1]");
}

// ------------------------------------------------------------------------------------
// Documents: round trip, hand-written minimal documents.

namespace {
void expect_same_numbers(const Robot& a, const Robot& b) {
  EXPECT_EQ(a.mass, b.mass);
  EXPECT_EQ(a.com, b.com);
  EXPECT_EQ(a.com_height, b.com_height);
  EXPECT_EQ(a.omega, b.omega);
  EXPECT_EQ(a.gravity, b.gravity);
  for (Side s : kSides) {
    const Foot &fa = a.foot(s), &fb = b.foot(s);
    EXPECT_EQ(fa.link, fb.link);
    EXPECT_EQ(fa.length, fb.length);
    EXPECT_EQ(fa.width, fb.width);
    EXPECT_EQ(fa.center, fb.center);
    EXPECT_EQ(fa.ankle, fb.ankle);
    EXPECT_EQ(fa.offset, fb.offset);
    EXPECT_EQ(fa.bounds_x, fb.bounds_x);
    EXPECT_EQ(fa.bounds_y, fb.bounds_y);
    EXPECT_EQ(fa.sole_xyz, fb.sole_xyz);
    EXPECT_EQ(fa.sole_rpy, fb.sole_rpy);
    EXPECT_EQ(fa.position, fb.position);
    EXPECT_EQ(fa.yaw, fb.yaw);
  }
  ASSERT_EQ(a.ft_sensors.size(), b.ft_sensors.size());
  for (std::size_t i = 0; i < a.ft_sensors.size(); ++i) {
    EXPECT_EQ(a.ft_sensors[i].name, b.ft_sensors[i].name);
    EXPECT_EQ(a.ft_sensors[i].foot, b.ft_sensors[i].foot);
    EXPECT_EQ(a.ft_sensors[i].height, b.ft_sensors[i].height);
    EXPECT_EQ(a.ft_sensors[i].offset, b.ft_sensors[i].offset);
    EXPECT_EQ(a.ft_sensors[i].position, b.ft_sensors[i].position);
  }
  EXPECT_EQ(a.imu.has_value(), b.imu.has_value());
  if (a.imu && b.imu) EXPECT_EQ(a.imu->position, b.imu->position);
  EXPECT_EQ(a.posture.joints, b.posture.joints);
  EXPECT_EQ(a.leveling.has_value(), b.leveling.has_value());
  if (a.leveling && b.leveling) {
    EXPECT_EQ(a.leveling->angle, b.leveling->angle);
    EXPECT_EQ(a.leveling->axis, b.leveling->axis);
    EXPECT_EQ(a.leveling->sole_tilt, b.leveling->sole_tilt);
    EXPECT_EQ(a.leveling->sole_z, b.leveling->sole_z);
  }
  EXPECT_EQ(a.step_cycle, b.step_cycle);
}

Robot round_trip(const Robot& r) {
  return robot_from_document(io::parse_document(robot_to_json(r).dump(2), "<round-trip>", "robot"));
}
}  // namespace

TEST(RobotDocument, RoundTripKeepsEveryNumber) {
  const Model m = parse_urdf(kTinyBiped, "tiny.urdf");
  DescribeOptions o;
  o.posture.joints = {{"r_hip", -0.3}, {"l_hip", -0.3}, {"r_ankle", 0.31}, {"l_ankle", 0.31}, {"neck", 0.7}};
  o.soles = {parse_sole_spec("r_foot:0.013,-0.004,-0.1:0.01,-0.02,0.03:0.2x0.1"), parse_sole_spec("l_foot:0,0,-0.1:0.2x0.1")};
  o.ft_links = {"r_ft", "torso"};
  o.step_cycle = 0.8;
  const Robot r = describe(m, o);
  expect_same_numbers(r, round_trip(r));
  EXPECT_EQ(robot_to_json(round_trip(r)), robot_to_json(r));

  // The committed document: what gait-sim / gait-react read (load_robot) writes back unchanged.
  const io::Json file = io::Json::parse(read_file(data("robot.json")));
  const Robot loaded = load_robot(data("robot.json").string());
  EXPECT_EQ(robot_to_json(loaded), file);
  expect_same_numbers(loaded, round_trip(loaded));
}

TEST(RobotDocument, RoundTripJvrc) {
  REQUIRE_JVRC();
  const Model m = load_urdf(jvrc("jvrc1.urdf").string());
  DescribeOptions o;
  o.posture = posture_from_document(io::parse_document(kHalfSitting, "hs.json", "posture"));
  o.soles = {load_sole_file(jvrc("R_ANKLE_P_S.rsdf").string()), load_sole_file(jvrc("L_ANKLE_P_S.rsdf").string())};
  const Robot r = describe(m, o);
  expect_same_numbers(r, round_trip(r));
}

TEST(RobotDocument, MinimalHandWrittenDocument) {
  TempDir tmp;
  write_file(tmp / "robot.json", R"({"schema": "gaitkit.robot/1", "mass": 58, "com_height": 0.81,
      "sole": {"length": 0.24, "width": 0.14}, "ft_height": 0.035})");
  const Robot r = load_robot((tmp / "robot.json").string());
  EXPECT_EQ(r.mass, 58.0);
  EXPECT_EQ(r.gravity, 9.81);
  EXPECT_EQ(r.omega, std::sqrt(9.81 / 0.81));
  EXPECT_EQ(r.com, Eigen::Vector3d(0, 0, 0.81));
  for (Side s : kSides) {
    const Foot& f = r.foot(s);
    EXPECT_EQ(f.bounds_x, (Interval{-0.12, 0.12}));
    EXPECT_EQ(f.bounds_y, (Interval{-0.07, 0.07}));
    EXPECT_FALSE(f.position.has_value());
    ASSERT_NE(r.ft_sensor(s), nullptr);
    EXPECT_EQ(r.ft_sensor(s)->height, 0.035);
  }
  EXPECT_FALSE(r.leveling.has_value());
  expect_same_numbers(r, round_trip(r));
  const auto res = run(gait_robot() + " check " + q(tmp / "robot.json"));
  EXPECT_EQ(res.exit_code, 0) << res.err;

  // Per-foot form with an offset rectangle and narrowed bounds kept as written.
  write_file(tmp / "feet.json", R"({"schema": "gaitkit.robot/1", "mass": 58, "com_height": 0.81, "gravity": 9.8,
      "feet": {"right": {"sole": {"length": 0.24, "width": 0.14}, "offset": [0.01, -0.005], "ankle_height": 0.105},
               "left": {"sole": {"length": 0.24, "width": 0.14}, "offset": [0.01, 0.005], "ankle_height": 0.105,
                        "bounds": {"x": [-0.1, 0.12], "y": [-0.05, 0.06]}}},
      "ft_sensors": [{"foot": "right", "height": 0.035}]})");
  const Robot f = load_robot((tmp / "feet.json").string());
  EXPECT_EQ(f.omega, std::sqrt(9.8 / 0.81));
  EXPECT_NEAR(f.foot(Side::Right).bounds_x[0], -0.11, 1e-15);
  EXPECT_NEAR(f.foot(Side::Right).bounds_x[1], 0.13, 1e-15);
  EXPECT_NEAR(f.foot(Side::Right).bounds_y[0], -0.075, 1e-15);
  EXPECT_NEAR(f.foot(Side::Right).bounds_y[1], 0.065, 1e-15);
  EXPECT_EQ(f.foot(Side::Left).bounds_x, (Interval{-0.1, 0.12}));
  EXPECT_EQ(f.foot(Side::Left).ankle_height(), 0.105);
  EXPECT_NE(f.ft_sensor(Side::Right), nullptr);
  EXPECT_EQ(f.ft_sensor(Side::Left), nullptr);
  expect_same_numbers(f, round_trip(f));
}

TEST(RobotTool, HelpStartsWithAnExampleAndStdoutIsTheDefault) {
  const auto help = run(gait_robot() + " --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("Example:\n  gait-robot describe"), std::string::npos) << help.out;
  TempDir tmp;
  write_file(tmp / "tiny.urdf", kTinyBiped);
  const std::string args = " describe " + q(tmp / "tiny.urdf") +
                           " --sole r_foot:0,0,-0.1:0.2x0.1 --sole l_foot:0,0,-0.1:0.2x0.1";
  const auto out = run(gait_robot() + args + " -o -");
  ASSERT_EQ(out.exit_code, 0) << out.err;
  EXPECT_EQ(io::Json::parse(out.out)["mass"], 20.0);
  // An error leaves no output file behind.
  const auto bad = run(gait_robot() + args + " --ft nope -o " + q(tmp / "out.json"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_FALSE(fs::exists(tmp / "out.json"));
  // No subcommand: usage error.
  EXPECT_EQ(run(gait_robot()).exit_code, 2);
}
