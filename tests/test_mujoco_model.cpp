// The MuJoCo model export (gait-robot describe --mjcf, sim/mjcf_export.h) and its loader
// (sim/mujoco_model.h): the compiled model against gaitkit's robot document, the contract's
// names, the legs' collisions, well-formed XML, standing under the position actuators (contact
// forces, F/T wrenches, ZMP, IMU), terrain boxes, errors, the committed
// data/robots/hrp2class.xml and JVRC-1.
#include <expat.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <set>

#include "gaitkit/io/error.h"
#include "gaitkit/robot/kinematics.h"
#include "gaitkit/robot/posture_json.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/robot/urdf.h"
#include "gaitkit/sim/mjcf_export.h"
#include "gaitkit/sim/mujoco_model.h"
#include "support/test_support.h"

using namespace gaitkit;
using robot::Side;
namespace fs = std::filesystem;
using test::read_file;
using test::run;
using test::TempDir;
using test::tool;
using test::write_file;

namespace {

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }
fs::path data(const std::string& name) { return test::source_dir() / "data" / "robots" / name; }
fs::path jvrc(const std::string& name) { return test::shared_dir() / "robots" / "jvrc1" / name; }

// The command of data/robots/README.md (without -o), writing the MJCF to `out` (of `urdf`, a
// variant of hrp2class.urdf).
std::string hrp2_command(const fs::path& out, const fs::path& urdf = data("hrp2class.urdf")) {
  return q(tool("gait-robot")) + " describe " + q(urdf) + " --posture " +
         q(data("hrp2class-walk-posture.json")) +
         " --foot r_foot --foot l_foot --ft r_foot_ft_sensor --ft l_foot_ft_sensor --step-cycle 0.8 --mjcf " + q(out);
}

Eigen::Vector3d v3(const mjtNum* p) { return Eigen::Vector3d(p[0], p[1], p[2]); }

struct Standing {
  double pelvis_drop = 0;        // root height change, m (> 0: lower)
  double pelvis_shift = 0;       // horizontal root displacement, m
  double contact_fz = 0;         // total floor contact f_z, N
  double ft_fz = 0;              // f_z of both F/T wrenches, N
  double below_sensors = 0;      // mass of the sensor bodies' subtrees, kg
  double zmp_vs_cop = 0;         // |F/T ZMP - contact CoP|, m
  double foot_zmp_vs_cop = 0;    // the same per foot (largest of the two), m
  double imu_acc = 0;            // |imu_acceleration|, m/s^2
  int sole_points[2] = {0, 0};
  int other_points = 0;
  int self_points = 0;           // largest number of robot-robot contacts over the run
  double step_us = 0;            // wall time of one mj_step, us
  double step_cpu_us = 0;        // process CPU time of one mj_step, us
  bool right_force_up = false;   // the right wrench's f_z is positive (ground pushing up)
};

// Stands the model for `seconds` at its keyframe under its position actuators.
Standing stand(const sim::MujocoModel& mm, double seconds) {
  const mjModel* m = mm.model.get();
  sim::MjDataPtr data = mm.make_data();
  mjData* d = data.get();
  const sim::MujocoIndex& x = mm.index;
  const Eigen::Vector3d p0 = v3(d->qpos + x.root_qpos);
  const int steps = static_cast<int>(std::lround(seconds / m->opt.timestep));
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  int self_points = 0;
  for (int i = 0; i < steps; ++i) {
    mj_step(m, d);
    if (i % 100 == 0) self_points = std::max(self_points, sim::floor_contacts(m, d, x).self_points);
  }
  const std::clock_t c1 = std::clock();
  const auto t1 = std::chrono::steady_clock::now();
  mj_forward(m, d);  // sensors and contacts of the final state
  Standing s;
  s.step_us = std::chrono::duration<double, std::micro>(t1 - t0).count() / steps;
  s.step_cpu_us = 1e6 * double(c1 - c0) / CLOCKS_PER_SEC / steps;
  const Eigen::Vector3d dp = v3(d->qpos + x.root_qpos) - p0;
  s.pelvis_drop = -dp.z();
  s.pelvis_shift = dp.head<2>().norm();
  const sim::FloorContacts c = sim::floor_contacts(m, d, x);
  s.contact_fz = c.total.force.z();
  s.sole_points[0] = c.soles[0].points;
  s.sole_points[1] = c.soles[1].points;
  s.other_points = c.other_points;
  s.self_points = std::max(self_points, c.self_points);
  const sim::Wrench wr = sim::ft_wrench(m, d, x, Side::Right), wl = sim::ft_wrench(m, d, x, Side::Left);
  s.ft_fz = wr.force.z() + wl.force.z();
  s.right_force_up = wr.force.z() > 0;
  for (int b : x.sensor_body) s.below_sensors += m->body_subtreemass[b];
  Eigen::Vector2d zmp;
  EXPECT_TRUE(sim::measured_zmp(wr, sim::ft_sensor_position(m, d, x, Side::Right), wl,
                                sim::ft_sensor_position(m, d, x, Side::Left), 0.0, zmp));
  s.zmp_vs_cop = (zmp - c.total.cop.head<2>()).norm();
  for (Side side : robot::kSides) {
    const std::size_t i = robot::index(side);
    Eigen::Vector2d p;
    EXPECT_TRUE(sim::foot_zmp(i == 0 ? wr : wl, sim::ft_sensor_position(m, d, x, side), 0.0, p));
    s.foot_zmp_vs_cop = std::max(s.foot_zmp_vs_cop, (p - c.soles[i].cop.head<2>()).norm());
  }
  s.imu_acc = sim::imu_acceleration(m, d, x).norm();
  return s;
}

void expect_stands(const sim::MujocoModel& mm, double mass, double gravity) {
  const Standing s = stand(mm, 2.0);
  const double mg = mass * gravity;
  std::printf("[ measured ] %s: after 2 s the pelvis is %.3g mm lower and %.3g mm away horizontally, contact f_z "
              "%.6g N (m g %.6g N), F/T f_z %.6g N, below the sensors %.3g kg, |ZMP - CoP| %.3g m (per foot %.3g m), "
              "|a_imu| %.3g m/s^2, mj_step %.1f us wall, %.1f us CPU\n",
              fs::path(mm.source).filename().c_str(), s.pelvis_drop * 1e3, s.pelvis_shift * 1e3, s.contact_fz, mg,
              s.ft_fz, s.below_sensors, s.zmp_vs_cop, s.foot_zmp_vs_cop, s.imu_acc, s.step_us, s.step_cpu_us);
  EXPECT_LT(std::abs(s.pelvis_drop), 0.005);
  EXPECT_LT(s.pelvis_shift, 0.02);  // the knees give under load: the pelvis moves back a few mm
  EXPECT_NEAR(s.contact_fz, mg, 0.01 * mg);
  EXPECT_NEAR(s.ft_fz + s.below_sensors * gravity, mg, 0.01 * mg);
  EXPECT_EQ(s.below_sensors, 0.0);  // massless sole boxes, sensor links without mass
  EXPECT_TRUE(s.right_force_up);   // the wrench is the ground reaction on the foot
  EXPECT_LT(s.zmp_vs_cop, 1e-3);
  EXPECT_LT(s.foot_zmp_vs_cop, 1e-3);
  EXPECT_LT(s.imu_acc, 0.05);
  EXPECT_EQ(s.sole_points[0], 4);
  EXPECT_EQ(s.sole_points[1], 4);
  EXPECT_EQ(s.other_points, 0);
  EXPECT_EQ(s.self_points, 0);
}

// Which leg a body is on: 0 right, 1 left (an ancestor or self of that foot's sensor body and
// not of the other's, or in its subtree), -1 the rest of the body.
int leg_of(const mjModel* m, const sim::MujocoIndex& x, int body) {
  auto ancestor_or_self = [&](int a, int b) {
    for (; b > 0; b = m->body_parentid[b])
      if (b == a) return true;
    return false;
  };
  for (int i = 0; i < 2; ++i) {
    const int own = x.sensor_body[std::size_t(i)], other = x.sensor_body[std::size_t(1 - i)];
    if ((ancestor_or_self(body, own) && !ancestor_or_self(body, other)) || ancestor_or_self(own, body)) return i;
  }
  return -1;
}

bool can_collide(const mjModel* m, int a, int b) {
  return (m->geom_contype[a] & m->geom_conaffinity[b]) || (m->geom_contype[b] & m->geom_conaffinity[a]);
}

// The legs' collisions (mjcf_export.h): every robot geom pair collides exactly when the two are
// on opposite legs; the soles and the torso/arm geoms (contype 0, conaffinity 1) touch the world
// only, as do the thighs and shanks besides the other leg; the other foot geoms touch the other
// leg only; each of `bodies` (a leg's thigh, shank and foot, right then left) has a leg geom.
void expect_leg_collisions(const sim::MujocoModel& mm, const std::vector<std::string>& bodies) {
  const mjModel* m = mm.model.get();
  const sim::MujocoIndex& x = mm.index;
  int leg_pairs = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    const int bg = m->geom_bodyid[g];
    if (bg == 0) continue;
    const int side = leg_of(m, x, bg);
    const bool sole = g == x.sole_geom[0] || g == x.sole_geom[1];
    // the foot: the sensor body and the foot body it is fixed to (both models)
    const bool foot = side >= 0 && (bg == x.sensor_body[std::size_t(side)] ||
                                    bg == m->body_parentid[x.sensor_body[std::size_t(side)]]);
    if (side < 0 || sole) {
      EXPECT_EQ(m->geom_contype[g], 0) << g;
      EXPECT_EQ(m->geom_conaffinity[g], 1) << g;
    }
    EXPECT_EQ(can_collide(m, g, x.floor_geom), side < 0 || sole || !foot) << mj_id2name(m, mjOBJ_BODY, bg) << " geom " << g;
    for (int h = g + 1; h < m->ngeom; ++h) {
      const int bh = m->geom_bodyid[h];
      if (bh == 0) continue;
      const int other = leg_of(m, x, bh);
      const bool opposite = side >= 0 && other >= 0 && side != other && !sole && h != x.sole_geom[0] && h != x.sole_geom[1];
      EXPECT_EQ(can_collide(m, g, h), opposite) << mj_id2name(m, mjOBJ_BODY, bg) << " / " << mj_id2name(m, mjOBJ_BODY, bh);
      leg_pairs += opposite;
    }
  }
  ASSERT_EQ(bodies.size(), 6u);
  std::vector<int> leg_geoms;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const int b = x.body(bodies[i]);
    EXPECT_EQ(leg_of(m, x, b), i < 3 ? 0 : 1) << bodies[i];
    int n = 0;
    for (int g = 0; g < m->ngeom; ++g)
      if (m->geom_bodyid[g] == b && g != x.sole_geom[0] && g != x.sole_geom[1]) ++n;
    EXPECT_GE(n, 1) << bodies[i] << " has no leg geom";
  }
  EXPECT_GE(leg_pairs, 9);   // thigh, shank, foot x the other leg's
  EXPECT_LE(leg_pairs, 16);  // few candidate pairs (the torso and arms are tested against the world only)
  EXPECT_EQ(m->nexclude, 0);  // no pair of opposite leg bodies touches at the posture
  for (int g : x.sole_geom) {
    EXPECT_EQ(m->geom_condim[g], 3);
    EXPECT_TRUE(can_collide(m, g, x.floor_geom));
  }
}

// Whether `text` is well-formed XML to expat (the parser of Python's ElementTree, stricter than
// TinyXML and MuJoCo's own: "--" inside a comment is an error); the error otherwise.
std::string xml_error(const std::string& text) {
  XML_Parser p = XML_ParserCreate(nullptr);
  std::string error;
  if (XML_Parse(p, text.data(), static_cast<int>(text.size()), 1) != XML_STATUS_OK)
    error = std::string(XML_ErrorString(XML_GetErrorCode(p))) + " at line " + std::to_string(XML_GetCurrentLineNumber(p));
  XML_ParserFree(p);
  return error;
}

}  // namespace

// ------------------------------------------------------------------------------------
// The committed model of the project robot.

TEST(MujocoModel, MassAndPoseAreTheRobotDocuments) {
  const robot::Robot r = robot::load_robot(data("robot.json").string());
  const sim::MujocoModel mm = sim::load_mujoco_model(data("hrp2class.xml").string());
  const mjModel* m = mm.model.get();
  EXPECT_NEAR(mj_getTotalmass(m), r.mass, 1e-9 * r.mass);
  const sim::MjDataPtr data = mm.make_data();
  const mjData* d = data.get();
  const sim::MujocoIndex& x = mm.index;
  // Whole-body COM at the initial pose: gait-robot's forward kinematics (robot.json).
  EXPECT_LT((v3(d->subtree_com + 3 * x.root_body) - r.com).norm(), 1e-6);
  for (Side side : robot::kSides) {
    const std::size_t i = robot::index(side);
    const robot::Foot& f = r.foot(side);
    // Soles on z = 0, level; foot origins where robot.json puts them.
    EXPECT_NEAR(d->site_xpos[3 * x.sole_site[i] + 2], 0.0, 1e-12);
    EXPECT_NEAR(d->site_xmat[9 * x.sole_site[i] + 8], 1.0, 1e-12);
    const int origin = mj_name2id(m, mjOBJ_SITE, side == Side::Right ? "rf_foot_origin" : "lf_foot_origin");
    ASSERT_GE(origin, 0);
    EXPECT_LT((v3(d->site_xpos + 3 * origin) - *f.position).norm(), 1e-12);
    // The bottom face of the sole box is on the sole plane, the box the sole rectangle.
    const int g = x.sole_geom[i];
    EXPECT_NEAR(m->geom_size[3 * g], f.length / 2, 1e-12);
    EXPECT_NEAR(m->geom_size[3 * g + 1], f.width / 2, 1e-12);
    EXPECT_NEAR(d->geom_xpos[3 * g + 2] - m->geom_size[3 * g + 2], 0.0, 1e-12);
    // F/T sites at the sensor frames; the soles on the sensor links.
    const robot::FtSensor* ft = r.ft_sensor(side);
    ASSERT_NE(ft, nullptr);
    EXPECT_LT((v3(d->site_xpos + 3 * x.sensor_site[i]) - *ft->position).norm(), 1e-12);
    EXPECT_EQ(std::string(mj_id2name(m, mjOBJ_BODY, x.sensor_body[i])), ft->name);
  }
  EXPECT_LT((v3(d->site_xpos + 3 * x.imu_site) - r.imu->position).norm(), 1e-12);
  // The keyframe is qpos0 with ctrl = the posture.
  for (int k = 0; k < m->nq; ++k) EXPECT_EQ(m->key_qpos[x.init_key * m->nq + k], m->qpos0[k]) << k;
  for (const auto& [joint, a] : x.actuators) {
    const auto it = r.posture.joints.find(joint);
    const double want = it == r.posture.joints.end() ? 0.0 : it->second;
    EXPECT_EQ(m->key_ctrl[x.init_key * m->nu + a.actuator], want) << joint;
    EXPECT_EQ(d->qpos[a.qpos], want) << joint;
  }
}

TEST(MujocoModel, ContractElementsAndParameters) {
  const std::string path = data("hrp2class.xml").string();
  const sim::MujocoModel mm = sim::load_mujoco_model(path);  // resolves every contract name
  const mjModel* m = mm.model.get();
  const sim::MujocoIndex& x = mm.index;
  const robot::Model urdf = robot::load_urdf(data("hrp2class.urdf").string());
  EXPECT_EQ(m->opt.timestep, 0.001);
  EXPECT_EQ(m->opt.integrator, mjINT_IMPLICIT);
  EXPECT_EQ(m->geom_type[x.floor_geom], mjGEOM_PLANE);
  EXPECT_EQ(m->body_rootid[x.root_body], x.root_body);
  EXPECT_EQ(std::string(mj_id2name(m, mjOBJ_BODY, x.root_body)), urdf.links[urdf.root].name);
  // One position actuator per moving URDF joint, limits and efforts from the URDF.
  int moving = 0;
  for (const robot::Joint& j : urdf.joints) {
    if (!j.movable()) continue;
    ++moving;
    const sim::ActuatedJoint& a = x.actuator(j.name);
    const sim::MjcfOptions defaults;
    EXPECT_EQ(m->actuator_gainprm[a.actuator * mjNGAIN], defaults.kp) << j.name;
    EXPECT_EQ(m->actuator_biasprm[a.actuator * mjNBIAS + 1], -defaults.kp) << j.name;
    EXPECT_EQ(m->actuator_biasprm[a.actuator * mjNBIAS + 2], -defaults.kv) << j.name;
    EXPECT_EQ(m->dof_damping[a.qvel], defaults.damping) << j.name;
    EXPECT_EQ(m->dof_armature[a.qvel], defaults.armature) << j.name;
    ASSERT_TRUE(j.lower && j.upper && j.effort) << j.name;
    EXPECT_EQ(m->actuator_ctrlrange[2 * a.actuator], *j.lower) << j.name;
    EXPECT_EQ(m->actuator_ctrlrange[2 * a.actuator + 1], *j.upper) << j.name;
    EXPECT_EQ(m->jnt_range[2 * a.joint], *j.lower) << j.name;
    EXPECT_EQ(m->jnt_range[2 * a.joint + 1], *j.upper) << j.name;
    EXPECT_TRUE(m->actuator_forcelimited[a.actuator]) << j.name;
    EXPECT_EQ(m->actuator_forcerange[2 * a.actuator + 1], *j.effort) << j.name;
  }
  EXPECT_EQ(moving, 30);
  EXPECT_EQ(m->nu, moving);
  // Collisions: the legs with each other and the world, the soles with the world.
  expect_leg_collisions(mm, {"r_thigh", "r_shank", "r_foot", "l_thigh", "l_shank", "l_foot"});
  // Sensor kinds on the sites the contract names.
  EXPECT_EQ(m->sensor_type[x.force[0].id], mjSENS_FORCE);
  EXPECT_EQ(m->sensor_type[x.torque[1].id], mjSENS_TORQUE);
  EXPECT_EQ(m->sensor_objid[x.force[0].id], x.sensor_site[0]);
  EXPECT_EQ(m->sensor_objid[x.torque[1].id], x.sensor_site[1]);
  EXPECT_EQ(m->sensor_type[x.imu_acc.id], mjSENS_ACCELEROMETER);
  EXPECT_EQ(m->sensor_type[x.imu_gyro.id], mjSENS_GYRO);
  EXPECT_EQ(m->sensor_type[x.imu_quat.id], mjSENS_FRAMEQUAT);
  EXPECT_EQ(m->sensor_objid[x.imu_acc.id], x.imu_site);
  EXPECT_THROW(x.actuator("no_such_joint"), InputError);
}

TEST(MujocoModel, StandsUnderThePositionActuators) {
  const robot::Robot r = robot::load_robot(data("robot.json").string());
  const sim::MujocoModel mm = sim::load_mujoco_model(data("hrp2class.xml").string());
  expect_stands(mm, r.mass, r.gravity);
  // At rest the IMU orientation is the chest's at the posture (upright here).
  const sim::MjDataPtr d = mm.make_data();
  EXPECT_NEAR(sim::imu_orientation(mm.model.get(), d.get(), mm.index).angularDistance(Eigen::Quaterniond::Identity()),
              0.0, 1e-9);
}

TEST(MujocoModel, TwoRunsAreIdentical) {
  const sim::MujocoModel mm = sim::load_mujoco_model(data("hrp2class.xml").string());
  auto run_once = [&] {
    sim::MjDataPtr d = mm.make_data();
    for (int i = 0; i < 300; ++i) mj_step(mm.model.get(), d.get());
    return std::vector<double>(d->qpos, d->qpos + mm.model->nq);
  };
  EXPECT_EQ(run_once(), run_once());
}

// Legs crossing (hip rolls at their inward limits, the rest at the posture) touch each other:
// robot-robot contacts, all between opposite legs, counted by floor_contacts as self_points;
// none at the posture.
TEST(MujocoModel, LegsCrossingTouchEachOther) {
  const sim::MujocoModel mm = sim::load_mujoco_model(data("hrp2class.xml").string());
  const mjModel* m = mm.model.get();
  sim::MjDataPtr data = mm.make_data();
  mjData* d = data.get();
  EXPECT_EQ(sim::floor_contacts(m, d, mm.index).self_points, 0);
  d->qpos[mm.index.actuator("r_hip_roll").qpos] = m->jnt_range[2 * mm.index.actuator("r_hip_roll").joint + 1];  // +0.35
  d->qpos[mm.index.actuator("l_hip_roll").qpos] = m->jnt_range[2 * mm.index.actuator("l_hip_roll").joint];      // -0.35
  mj_forward(m, d);
  const sim::FloorContacts c = sim::floor_contacts(m, d, mm.index);
  EXPECT_GT(c.self_points, 0);
  int self = 0;
  for (int k = 0; k < d->ncon; ++k) {
    const int b1 = m->geom_bodyid[d->contact[k].geom1], b2 = m->geom_bodyid[d->contact[k].geom2];
    if (b1 == 0 || b2 == 0) continue;
    ++self;
    EXPECT_EQ(leg_of(m, mm.index, b1) + leg_of(m, mm.index, b2), 1)
        << mj_id2name(m, mjOBJ_BODY, b1) << " / " << mj_id2name(m, mjOBJ_BODY, b2);
  }
  EXPECT_EQ(self, c.self_points);
}

// The exported MJCF is well-formed XML for a strict parser: the committed model, and an export
// of a robot whose name and file name hold "--" (both go into the header comment).
TEST(MujocoModel, ExportIsWellFormedXml) {
  ASSERT_NE(xml_error("<!-- gait-robot describe --mjcf -->\n<mujoco/>"), "");  // the parser is strict
  EXPECT_EQ(xml_error(read_file(data("hrp2class.xml"))), "");
  TempDir tmp;
  std::string urdf = read_file(data("hrp2class.urdf"));
  const std::string name = "<robot name=\"hrp2class\">";
  ASSERT_NE(urdf.find(name), std::string::npos);
  urdf.replace(urdf.find(name), name.size(), "<robot name=\"hrp2--class-\">");
  write_file(tmp / "hrp2--class-.urdf", urdf);
  const auto res = run(hrp2_command(tmp / "m.xml", tmp / "hrp2--class-.urdf") + " -o " + q(tmp / "robot.json"));
  ASSERT_EQ(res.exit_code, 0) << res.err;
  const std::string xml = read_file(tmp / "m.xml");
  EXPECT_EQ(xml_error(xml), "");
  EXPECT_NE(xml.find("'hrp2- -class-' (hrp2- -class-.urdf)"), std::string::npos) << xml.substr(0, 300);
}

// Opposite leg bodies that touch at the posture are excluded, not a permanent self-contact:
// hips 0.11 m apart overlap the thighs (radius 0.06 m) and the feet (0.14 m wide), not the
// shanks (radius 0.05 m).
TEST(MujocoModel, LegsTouchingAtThePostureAreExcluded) {
  TempDir tmp;
  std::string urdf = read_file(data("hrp2class.urdf"));
  for (const auto& [from, to] : {std::pair{"xyz=\"0 -0.09 0\"", "xyz=\"0 -0.055 0\""}, std::pair{"xyz=\"0 0.09 0\"", "xyz=\"0 0.055 0\""}}) {
    ASSERT_NE(urdf.find(from), std::string::npos) << from;
    urdf.replace(urdf.find(from), std::strlen(from), to);
  }
  write_file(tmp / "narrow.urdf", urdf);
  const auto res = run(hrp2_command(tmp / "narrow.xml", tmp / "narrow.urdf") + " -o " + q(tmp / "robot.json"));
  ASSERT_EQ(res.exit_code, 0) << res.err;
  const sim::MujocoModel mm = sim::load_mujoco_model((tmp / "narrow.xml").string());
  const mjModel* m = mm.model.get();
  std::set<std::set<std::string>> excluded;
  for (int k = 0; k < m->nexclude; ++k) {
    const int sig = m->exclude_signature[k];
    excluded.insert({mj_id2name(m, mjOBJ_BODY, (sig >> 16) - 1), mj_id2name(m, mjOBJ_BODY, (sig & 0xFFFF) - 1)});
  }
  EXPECT_EQ(excluded, (std::set<std::set<std::string>>{{"r_thigh", "l_thigh"}, {"r_foot", "l_foot"}}));
  const std::string xml = read_file(tmp / "narrow.xml");
  EXPECT_TRUE(xml.find("(touching\n    at the posture): r_thigh with l_thigh") != std::string::npos ||
              xml.find("(touching\n    at the posture): l_thigh with r_thigh") != std::string::npos)
      << xml.substr(0, 2000);
  const sim::MjDataPtr d = mm.make_data();
  EXPECT_EQ(sim::floor_contacts(m, d.get(), mm.index).self_points, 0);
}

// ------------------------------------------------------------------------------------
// Terrain.

TEST(MujocoTerrain, BoxTopAtTheStepHeight) {
  const robot::Robot r = robot::load_robot(data("robot.json").string());
  plan::Footsteps walk;
  walk.source = "walk.json";
  plan::Step s0, s1, s2;
  s0.side = plan::Side::Right;
  s0.position = {0, -0.09, 0};
  s1.side = plan::Side::Left;
  s1.position = {0.5, 0.09, 0.1};
  s1.yaw = 0.3;
  s2.side = plan::Side::Unspecified;
  s2.position = {1.0, 0, 0.05};
  walk.steps = {s0, s1, s2};
  const std::vector<sim::TerrainBox> boxes = sim::terrain_for_walk(walk, r, 0.02);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_EQ(boxes[0].name, "step_1");
  EXPECT_EQ(boxes[1].name, "step_2");
  const sim::MujocoModel mm = sim::load_mujoco_model(data("hrp2class.xml").string(), boxes);
  const mjModel* m = mm.model.get();
  sim::MjDataPtr data = mm.make_data();
  // Rays down from 1 m onto the corners of the left sole rectangle at step 1 (and 1 cm
  // inside the margin beyond them) hit its top face at z = 0.1.
  const robot::Foot& left = r.foot(Side::Left);
  const Eigen::Matrix3d R = plan::yaw_rotation(s1.yaw);
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0}) {
      const Eigen::Vector2d corner = left.offset + Eigen::Vector2d(sx * (left.length / 2 + 0.01), sy * (left.width / 2 + 0.01));
      const Eigen::Vector3d p = s1.position + R * Eigen::Vector3d(corner.x(), corner.y(), 0);
      const mjtNum from[3] = {p.x(), p.y(), 1.0}, down[3] = {0, 0, -1};
      int geom = -1;
      const double dist = mj_ray(m, data.get(), from, down, nullptr, 1, -1, &geom);
      EXPECT_NEAR(1.0 - dist, 0.1, 1e-9) << sx << " " << sy;
      EXPECT_EQ(geom, mj_name2id(m, mjOBJ_GEOM, "step_1"));
    }
  // The unspecified step covers both feet's rectangles: top at 0.05 at its origin.
  const mjtNum from[3] = {1.0, 0, 1.0}, down[3] = {0, 0, -1};
  int geom = -1;
  EXPECT_NEAR(1.0 - mj_ray(m, data.get(), from, down, nullptr, 1, -1, &geom), 0.05, 1e-9);
  // Terrain boxes take the floor's contact parameters.
  const int b = mj_name2id(m, mjOBJ_GEOM, "step_1");
  EXPECT_EQ(m->geom_contype[b], m->geom_contype[mm.index.floor_geom]);
  EXPECT_EQ(m->geom_conaffinity[b], m->geom_conaffinity[mm.index.floor_geom]);
  // A step below the floor cannot be modelled.
  walk.steps[2].position.z() = -0.05;
  try {
    sim::terrain_for_walk(walk, r);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("walk.json: /steps/2: z = -0.05 is below the floor", 0), 0u) << e.what();
  }
}

TEST(MujocoTerrain, FootStandsOnABox) {
  // The whole robot on a 0.1 m platform under both feet stands 0.1 m higher.
  const robot::Robot r = robot::load_robot(data("robot.json").string());
  const sim::MujocoModel mm = sim::load_mujoco_model(
      data("hrp2class.xml").string(), {sim::TerrainBox{"platform", {0, 0, 0.05}, {0.3, 0.3, 0.05}, 0}});
  sim::MjDataPtr data = mm.make_data();
  mjData* d = data.get();
  d->qpos[mm.index.root_qpos + 2] += 0.1;
  for (int i = 0; i < 1000; ++i) mj_step(mm.model.get(), d);
  mj_forward(mm.model.get(), d);
  for (int s : mm.index.sole_site) EXPECT_NEAR(d->site_xpos[3 * s + 2], 0.1, 0.003);
  const sim::FloorContacts c = sim::floor_contacts(mm.model.get(), d, mm.index);
  EXPECT_NEAR(c.total.force.z(), r.mass * r.gravity, 0.01 * r.mass * r.gravity);
}

// ------------------------------------------------------------------------------------
// Errors.

TEST(MujocoModelErrors, MissingAndMalformedFiles) {
  TempDir tmp;
  auto message = [](const std::string& path) {
    try {
      sim::load_mujoco_model(path);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string missing = (tmp / "missing.xml").string();
  const std::string m1 = message(missing);
  EXPECT_EQ(m1.rfind(missing + ": MuJoCo: ", 0), 0u) << m1;
  EXPECT_GT(m1.size(), missing.size() + 12) << m1;  // MuJoCo's own words follow
  EXPECT_EQ(m1.find('\n'), std::string::npos) << m1;

  write_file(tmp / "broken.xml", "<mujoco><worldbody><body></mujoco>");
  const std::string broken = (tmp / "broken.xml").string();
  const std::string m2 = message(broken);
  EXPECT_EQ(m2.rfind(broken + ": MuJoCo: ", 0), 0u) << m2;
  EXPECT_NE(m2.find("rror"), std::string::npos) << m2;  // "XML Error: ..."
  EXPECT_EQ(m2.find('\n'), std::string::npos) << m2;

  // A model MuJoCo compiles but without the contract's elements.
  write_file(tmp / "plain.xml", "<mujoco><worldbody><geom name='floor' type='plane' size='1 1 1'/></worldbody></mujoco>");
  const std::string plain = (tmp / "plain.xml").string();
  EXPECT_EQ(message(plain), plain + ": no joint named 'root' (gait-robot describe --mjcf writes it)");
}

// ------------------------------------------------------------------------------------
// gait-robot describe --mjcf.

TEST(MujocoCli, WritesTheModelAtomically) {
  TempDir tmp;
  const auto res = run(hrp2_command(tmp / "model.xml") + " -o " + q(tmp / "robot.json"));
  ASSERT_EQ(res.exit_code, 0) << res.err;
  EXPECT_EQ(res.err, "");
  int files = 0;
  for (const auto& e : fs::directory_iterator(tmp.path())) ++files, (void)e;
  EXPECT_EQ(files, 2);  // model.xml, robot.json: no temporary left behind
  const sim::MujocoModel mm = sim::load_mujoco_model((tmp / "model.xml").string());
  EXPECT_EQ(mm.model->nu, 30);
  const std::string text = read_file(tmp / "model.xml");
  EXPECT_EQ(text.rfind("<!--", 0), 0u);  // the header comment comes first
  EXPECT_NE(text.find("Generated by gaitkit " + std::string("0.1.0")), std::string::npos);

  // A folder that does not exist is created (as for every output); a path through a
  // regular file cannot be: exit 2, one line naming the file, nothing written.
  const auto made = run(hrp2_command(tmp / "new-dir" / "model.xml") + " -o " + q(tmp / "robot3.json"));
  EXPECT_EQ(made.exit_code, 0) << made.err;
  EXPECT_TRUE(fs::exists(tmp / "new-dir" / "model.xml"));
  const fs::path bad = tmp / "robot.json" / "model.xml";
  const auto fail = run(hrp2_command(bad) + " -o " + q(tmp / "robot2.json"));
  EXPECT_EQ(fail.exit_code, 2) << fail.err;
  EXPECT_NE(fail.err.find(bad.string()), std::string::npos) << fail.err;
  EXPECT_EQ(std::count(fail.err.begin(), fail.err.end(), '\n'), 1) << fail.err;
  EXPECT_FALSE(fs::exists(tmp / "robot2.json"));
}

// --effort JOINT=LIMIT replaces the URDF's effort in the model's actuator force range: a
// name or a glob, the last match winning; the other actuators keep the URDF's. A pattern
// matching no actuated joint and a limit that is not a positive number are usage errors:
// exit 2, one line, nothing written.
TEST(MujocoCli, EffortOverridesTheUrdfsLimits) {
  TempDir tmp;
  auto forcerange = [&](const std::string& text, const std::string& joint) {
    const auto at = text.find("<general name=\"" + joint + "\"");
    const auto fr = text.find("forcerange=\"", at);
    return text.substr(fr + 12, text.find('"', fr + 12) - fr - 12);
  };
  const auto res = run(hrp2_command(tmp / "m.xml") + " --effort '*_knee=500' --effort 'r_knee=123.5' -o " + q(tmp / "r.json"));
  ASSERT_EQ(res.exit_code, 0) << res.err;
  const std::string text = read_file(tmp / "m.xml");
  EXPECT_EQ(forcerange(text, "r_knee"), "-123.5 123.5");
  EXPECT_EQ(forcerange(text, "l_knee"), "-500 500");
  EXPECT_EQ(forcerange(text, "r_hip_pitch"), "-300 300") << "the URDF's";
  EXPECT_NE(text.find("--effort &apos;*_knee=500&apos; --effort &apos;r_knee=123.5&apos;"), std::string::npos)
      << "the command recorded in the model";
  EXPECT_NO_THROW(sim::load_mujoco_model((tmp / "m.xml").string()));
  struct Case {
    std::string flag, error;
  };
  for (const Case& c : {Case{"'nope*=100'", "gait-robot: --effort: 'nope*' matches no actuated joint of the URDF\n"},
                        Case{"'r_knee=-3'", "gait-robot: --effort: 'r_knee=-3': expected JOINT=LIMIT, a joint name or glob and a positive force limit (N m)\n"},
                        Case{"'r_knee'", "gait-robot: --effort: 'r_knee': expected JOINT=LIMIT, a joint name or glob and a positive force limit (N m)\n"},
                        Case{"'=5'", "gait-robot: --effort: '=5': expected JOINT=LIMIT, a joint name or glob and a positive force limit (N m)\n"},
                        Case{"'r_knee=inf'", "gait-robot: --effort: 'r_knee=inf': expected JOINT=LIMIT, a joint name or glob and a positive force limit (N m)\n"}}) {
    const auto bad = run(hrp2_command(tmp / "bad.xml") + " --effort " + c.flag + " -o " + q(tmp / "bad.json"));
    EXPECT_EQ(bad.exit_code, 2) << c.flag;
    EXPECT_EQ(bad.err, c.error);
    EXPECT_FALSE(fs::exists(tmp / "bad.xml"));
    EXPECT_FALSE(fs::exists(tmp / "bad.json"));
  }
  const auto alone = run(q(tool("gait-robot")) + " describe " + q(data("hrp2class.urdf")) + " --foot r_foot --foot l_foot" +
                         " --effort 'r_knee=5' -o " + q(tmp / "bad.json"));
  EXPECT_EQ(alone.exit_code, 2);
  EXPECT_EQ(alone.err, "gait-robot: --effort: only with --mjcf (it sets the MuJoCo model's actuator limits)\n");
  EXPECT_FALSE(fs::exists(tmp / "bad.json"));
}

TEST(MujocoCli, RobotWithoutForceSensorsIsExit2) {
  // A tiny biped with feet but no sensor-named frames: --mjcf cannot place the F/T sites.
  TempDir tmp;
  std::string urdf = R"(<robot name="tiny">
  <link name="base"><inertial><mass value="10"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>)";
  for (const char* side : {"r", "l"}) {
    const std::string y = side[0] == 'r' ? "-0.1" : "0.1";
    urdf += std::string(R"(
  <joint name=")") + side + R"(_hip" type="revolute"><parent link="base"/><child link=")" + side +
            R"(_foot"/><origin xyz="0 )" + y + R"( -0.5"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="100" velocity="1"/></joint>
  <link name=")" + side + R"(_foot"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.05"/><geometry><box size="0.2 0.1 0.02"/></geometry></collision></link>)";
  }
  urdf += R"(
  <joint name="imu_joint" type="fixed"><parent link="base"/><child link="imu"/></joint>
  <link name="imu"/>
</robot>
)";
  write_file(tmp / "tiny.urdf", urdf);
  const auto res = run(q(tool("gait-robot")) + " describe " + q(tmp / "tiny.urdf") + " --mjcf " + q(tmp / "tiny.xml"));
  EXPECT_EQ(res.exit_code, 2) << res.err;
  EXPECT_EQ(res.err, "gait-robot: " + (tmp / "tiny.urdf").string() + ": --mjcf: no force/torque sensor frame on the right foot (give --ft LINK)\n");
  EXPECT_FALSE(fs::exists(tmp / "tiny.xml"));
}

TEST(MujocoData, CommittedModelIsUpToDate) {
  // The command of data/robots/README.md, run again: the same bytes.
  TempDir tmp;
  const auto res = run(hrp2_command(tmp / "hrp2class.xml") + " -o " + q(tmp / "robot.json"));
  ASSERT_EQ(res.exit_code, 0) << res.err;
  EXPECT_TRUE(read_file(tmp / "hrp2class.xml") == read_file(data("hrp2class.xml")))
      << "data/robots/hrp2class.xml is stale: regenerate it with the command in data/robots/README.md";
}

// ------------------------------------------------------------------------------------
// JVRC-1 (../shared).

TEST(MujocoJvrc1, ExportsAndStands) {
  GAITKIT_REQUIRE_SHARED();
  if (!fs::exists(jvrc("jvrc1.urdf"))) GTEST_SKIP() << jvrc("jvrc1.urdf") << " not found: JVRC-1 absent, test skipped";
  TempDir tmp;
  const auto res = run(q(tool("gait-robot")) + " describe " + q(jvrc("jvrc1.urdf")) + " --posture " +
                       q(jvrc("half-sitting.json")) + " --sole-file " + q(jvrc("R_ANKLE_P_S.rsdf")) + " --sole-file " +
                       q(jvrc("L_ANKLE_P_S.rsdf")) + " --ft rfsensor --ft lfsensor --mjcf " + q(tmp / "jvrc1.xml") +
                       " -o " + q(tmp / "robot.json"));
  ASSERT_EQ(res.exit_code, 0) << res.err;
  const robot::Robot r = robot::load_robot((tmp / "robot.json").string());
  EXPECT_NEAR(r.mass, 62.4, 1e-9);
  const sim::MujocoModel mm = sim::load_mujoco_model((tmp / "jvrc1.xml").string());
  EXPECT_NEAR(mj_getTotalmass(mm.model.get()), r.mass, 1e-9 * r.mass);
  const sim::MjDataPtr d = mm.make_data();
  EXPECT_LT((v3(d->subtree_com + 3 * mm.index.root_body) - r.com).norm(), 1e-6);
  expect_stands(mm, r.mass, r.gravity);
  // The legs' meshes approximated: capsules on the thigh and shank links, a box on the foot.
  expect_leg_collisions(mm, {"R_HIP_Y_S", "R_KNEE_S", "R_ANKLE_P_S", "L_HIP_Y_S", "L_KNEE_S", "L_ANKLE_P_S"});
  const mjModel* m = mm.model.get();
  for (const char* b : {"R_HIP_Y_S", "R_KNEE_S", "L_HIP_Y_S", "L_KNEE_S"})
    for (int g = 0; g < m->ngeom; ++g)
      if (m->geom_bodyid[g] == mm.index.body(b)) EXPECT_EQ(m->geom_type[g], mjGEOM_CAPSULE) << b;
  const std::string xml = read_file(tmp / "jvrc1.xml");
  EXPECT_EQ(xml_error(xml), "");
  EXPECT_NE(xml.find("R_HIP_Y_S (r 0.0539 m)"), std::string::npos);  // sqrt(I / m): 3 kg, 0.00871 kg m^2
}
