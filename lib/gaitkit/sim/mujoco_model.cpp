#include "gaitkit/sim/mujoco_model.h"

#include <mujoco/mujoco.h>
#include <tinyxml.h>  // TinyXML v1, the XML library of bookworm's urdfdom (see robot/sole.cpp)

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "gaitkit/io/error.h"
#include "gaitkit/io/json.h"
#include "gaitkit/io/text.h"

namespace gaitkit::sim {

void MjModelDeleter::operator()(mjModel* m) const { mj_deleteModel(m); }
void MjDataDeleter::operator()(mjData* d) const { mj_deleteData(d); }

namespace {

using io::format_number;
constexpr std::array<const char*, 2> kPrefix{"rf", "lf"};  // by robot::index(Side)

// MuJoCo's messages may span lines ("XML Error: ...\nElement 'x', line 3"): one line here.
std::string one_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  std::string out;
  for (char c : s) {
    if (c == '\n')
      out += "; ";
    else if (c != '\r')
      out += c;
  }
  return out;
}

std::string base_name(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

int require_id(const mjModel* m, mjtObj type, const char* what, const std::string& name, const std::string& source) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw InputError(source + ": no " + what + " named '" + name + "' (gait-robot describe --mjcf writes it)");
  return id;
}

SensorSlot require_sensor(const mjModel* m, const std::string& name, int dim, const std::string& source) {
  SensorSlot s;
  s.id = require_id(m, mjOBJ_SENSOR, "sensor", name, source);
  s.adr = m->sensor_adr[s.id];
  s.dim = m->sensor_dim[s.id];
  if (s.dim != dim)
    throw InputError(source + ": sensor '" + name + "' has " + std::to_string(s.dim) + " values, expected " +
                     std::to_string(dim));
  return s;
}

// TinyXML 2.6.2 reads past the terminating NUL when the text ends inside a multi-byte UTF-8
// sequence (see parse_urdf): four more NULs keep it inside; the text it parses is unchanged.
void parse_xml(TiXmlDocument& doc, const std::string& text) {
  std::string padded(text);
  padded.append(4, '\0');
  doc.Parse(padded.c_str());
}

// MuJoCo allocates mjData while it compiles (and again for each mj_makeData) with an arena
// that grows with <size>: without nstack, about 5 njmax^2 numbers (njmax 7506 in a 24 kB
// file: a 2.3 GB allocation). Refused above these bounds (one mjData under about 200 MB;
// gait-robot describe --mjcf writes njmax 1000, nconmax 200). Text that is not XML is left
// to MuJoCo's words.
void check_mujoco_sizes(const std::string& text, const std::string& path) {
  struct Bound {
    const char* attribute;
    double max;
  };
  static constexpr Bound kBounds[] = {{"njmax", 2000}, {"nconmax", 2000}, {"nstack", 25e6}, {"nuserdata", 25e6}};
  TiXmlDocument doc;
  parse_xml(doc, text);
  const TiXmlElement* root = doc.Error() ? nullptr : doc.RootElement();
  for (const TiXmlElement* size = root ? root->FirstChildElement("size") : nullptr; size;
       size = size->NextSiblingElement("size"))
    for (const Bound& b : kBounds) {
      double v = 0;
      if (size->QueryDoubleAttribute(b.attribute, &v) == TIXML_SUCCESS && v > b.max)
        throw InputError(path + ": <size " + b.attribute + "=\"" + size->Attribute(b.attribute) +
                         "\">: more than gaitkit's bound " + format_number(b.max) +
                         " (MuJoCo's mjData would grow with it)");
    }
}

// MuJoCo's collision (libccd's MPR on box, cylinder and mesh pairs) did not finish in five
// minutes on a model with a box of half size 1.1e75 m (fuzz_mjcf): a compiled model is
// refused when a geom's size or position, a body's position or a joint's reference or
// keyframe value is not finite or beyond kMaxExtent (m, rad; a humanoid is metres large).
constexpr double kMaxExtent = 1000;
void check_mujoco_extent(const mjModel* m, const std::string& path) {
  auto named = [&](const char* what, int type, int id) {
    const char* name = mj_id2name(m, type, id);
    return std::string(what) + " " + (name ? "'" + std::string(name) + "'" : "#" + std::to_string(id));
  };
  auto check = [&](const std::string& what, const mjtNum* v, int n) {
    for (int k = 0; k < n; ++k)
      if (!(std::abs(v[k]) <= kMaxExtent))
        throw InputError(path + ": MuJoCo model: " + what + ": " + format_number(v[k]) + " is beyond gaitkit's bound " +
                         format_number(kMaxExtent) + " (m, rad): not a robot model");
  };
  for (int g = 0; g < m->ngeom; ++g) {
    check(named("size of geom", mjOBJ_GEOM, g), m->geom_size + 3 * g, 3);
    check(named("position of geom", mjOBJ_GEOM, g), m->geom_pos + 3 * g, 3);
  }
  for (int b = 0; b < m->nbody; ++b) check(named("position of body", mjOBJ_BODY, b), m->body_pos + 3 * b, 3);
  check("qpos0", m->qpos0, m->nq);
  for (int k = 0; k < m->nkey; ++k) check(named("qpos of keyframe", mjOBJ_KEY, k), m->key_qpos + k * m->nq, m->nq);
}

Eigen::Vector3d vec3(const mjtNum* p) { return Eigen::Vector3d(p[0], p[1], p[2]); }
Eigen::Matrix3d mat3(const mjtNum* p) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(p);
}

std::string triple(const Eigen::Vector3d& v) {
  return format_number(v.x()) + " " + format_number(v.y()) + " " + format_number(v.z());
}

}  // namespace

MjModelPtr compile_mujoco_text(const std::string& text, const std::string& path) {
  // The text is handed to MuJoCo through its virtual file system under the file's base
  // name (MuJoCo looks files up there without their directory), so that no temporary file
  // is written and relative asset paths still resolve from the file's directory.
  // mjVFS is a 2 MB table (mjMAXVFS names): one per thread, kept, because allocating and
  // zeroing a fresh one cost more than compiling a small model (33 ms a call under ASan).
  thread_local const std::unique_ptr<mjVFS> vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  check_mujoco_sizes(text, path);
  const std::string name = base_name(path).empty() ? "model.xml" : base_name(path);
  if (name.size() >= mjMAXVFSNAME) throw InputError(path + ": MuJoCo: file name too long");
  if (mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(text.size())) != 0)
    throw InputError(path + ": MuJoCo: cannot hold the text in its virtual file system");
  const int file = mj_findFileVFS(vfs.get(), name.c_str());
  std::memcpy(vfs->filedata[file], text.data(), text.size());
  char error[1024] = "";
  mjModel* m = mj_loadXML(path.c_str(), vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (!m) throw InputError(path + ": MuJoCo: " + one_line(error));
  MjModelPtr model(m);
  check_mujoco_extent(m, path);
  return model;
}

const ActuatedJoint& MujocoIndex::actuator(const std::string& joint) const {
  const auto it = actuators.find(joint);
  if (it == actuators.end()) throw InputError(source + ": no actuator named '" + joint + "'");
  return it->second;
}

int MujocoIndex::body(const std::string& name) const {
  const auto it = bodies.find(name);
  if (it == bodies.end()) throw InputError(source + ": no body named '" + name + "'");
  return it->second;
}

MujocoIndex index_mujoco_model(const mjModel* m, const std::string& source) {
  MujocoIndex x;
  x.source = source;
  x.root_joint = require_id(m, mjOBJ_JOINT, "joint", "root", source);
  if (m->jnt_type[x.root_joint] != mjJNT_FREE) throw InputError(source + ": joint 'root' is not a free joint");
  x.root_body = m->jnt_bodyid[x.root_joint];
  x.root_qpos = m->jnt_qposadr[x.root_joint];
  x.root_qvel = m->jnt_dofadr[x.root_joint];
  for (robot::Side side : robot::kSides) {
    const std::size_t i = robot::index(side);
    const std::string p = kPrefix[i];
    x.force[i] = require_sensor(m, p + "_force", 3, source);
    x.torque[i] = require_sensor(m, p + "_torque", 3, source);
    x.sensor_site[i] = require_id(m, mjOBJ_SITE, "site", p + "_sensor", source);
    x.sole_site[i] = require_id(m, mjOBJ_SITE, "site", p + "_sole_site", source);
    x.sole_geom[i] = require_id(m, mjOBJ_GEOM, "geom", p + "_sole", source);
    x.sensor_body[i] = m->geom_bodyid[x.sole_geom[i]];
    if (m->site_bodyid[x.sensor_site[i]] != x.sensor_body[i])
      throw InputError(source + ": site '" + p + "_sensor' and geom '" + p + "_sole' are on different bodies");
  }
  x.imu_acc = require_sensor(m, "imu_acc", 3, source);
  x.imu_gyro = require_sensor(m, "imu_gyro", 3, source);
  x.imu_quat = require_sensor(m, "imu_quat", 4, source);
  x.imu_site = require_id(m, mjOBJ_SITE, "site", "imu", source);
  x.floor_geom = require_id(m, mjOBJ_GEOM, "geom", "floor", source);
  x.init_key = require_id(m, mjOBJ_KEY, "keyframe", "init", source);
  for (int a = 0; a < m->nu; ++a) {
    const char* name = mj_id2name(m, mjOBJ_ACTUATOR, a);
    if (!name || m->actuator_trntype[a] != mjTRN_JOINT) continue;
    const int j = m->actuator_trnid[2 * a];
    x.actuators[name] = ActuatedJoint{a, j, m->jnt_qposadr[j], m->jnt_dofadr[j]};
  }
  for (int b = 1; b < m->nbody; ++b)
    if (const char* name = mj_id2name(m, mjOBJ_BODY, b)) x.bodies[name] = b;
  return x;
}

MjDataPtr MujocoModel::make_data() const {
  MjDataPtr d(mj_makeData(model.get()));
  if (!d) throw std::runtime_error(source + ": MuJoCo: cannot allocate mjData");
  reset_to_init(model.get(), d.get(), index);
  return d;
}

void reset_to_init(const mjModel* m, mjData* d, const MujocoIndex& index) {
  mj_resetDataKeyframe(m, d, index.init_key);
  mj_forward(m, d);
}

std::string with_terrain(const std::string& mjcf, const std::string& path, const std::vector<TerrainBox>& terrain) {
  TiXmlDocument doc;
  parse_xml(doc, mjcf);
  if (doc.Error()) throw InputError(path + ": " + doc.ErrorDesc());
  TiXmlElement* root = doc.RootElement();
  TiXmlElement* world = root ? root->FirstChildElement("worldbody") : nullptr;
  if (!world) throw InputError(path + ": no <worldbody> to add the terrain boxes to");
  const TiXmlElement* floor = nullptr;
  for (const TiXmlElement* g = world->FirstChildElement("geom"); g; g = g->NextSiblingElement("geom"))
    if (const char* n = g->Attribute("name"); n && std::string(n) == "floor") floor = g;
  if (!floor) throw InputError(path + ": no geom named 'floor' in <worldbody>");
  for (const TerrainBox& b : terrain) {
    TiXmlElement geom("geom");
    geom.SetAttribute("name", b.name);
    geom.SetAttribute("type", "box");
    geom.SetAttribute("pos", triple(b.center));
    geom.SetAttribute("size", triple(b.half_size));
    geom.SetAttribute("quat", format_number(std::cos(b.yaw / 2)) + " 0 0 " + format_number(std::sin(b.yaw / 2)));
    for (const char* a : {"contype", "conaffinity", "condim", "friction", "solref", "solimp", "priority"})
      if (const char* v = floor->Attribute(a)) geom.SetAttribute(a, v);
    world->InsertEndChild(geom);
  }
  TiXmlPrinter printer;
  doc.Accept(&printer);
  return printer.CStr();
}

MujocoModel load_mujoco_model(const std::string& path, const std::vector<TerrainBox>& terrain) {
  MujocoModel out;
  out.source = path;
  if (std::ifstream in(path, std::ios::binary); in) {  // a file that does not read: MuJoCo's words below
    std::ostringstream text;
    text << in.rdbuf();
    check_mujoco_sizes(text.str(), path);
  }
  char error[1024] = "";
  mjModel* plain = mj_loadXML(path.c_str(), nullptr, error, sizeof error);  // MuJoCo's words for a bad file
  if (!plain) throw InputError(path + ": MuJoCo: " + one_line(error));
  out.model.reset(plain);
  check_mujoco_extent(plain, path);
  if (!terrain.empty()) out.model = compile_mujoco_text(with_terrain(io::read_text(path), path, terrain), path);
  out.index = index_mujoco_model(out.model.get(), path);
  return out;
}

std::vector<TerrainBox> terrain_for_walk(const plan::Footsteps& walk, const robot::Robot& robot, double margin) {
  std::vector<TerrainBox> boxes;
  for (std::size_t i = 0; i < walk.steps.size(); ++i) {
    const plan::Step& s = walk.steps[i];
    const double z = s.position.z();
    if (z < 0)
      throw InputError(walk.source + ": /steps/" + std::to_string(i) + ": z = " + format_number(z) +
                       " is below the floor: the MuJoCo terrain is the floor plane z = 0 with boxes on it");
    if (z == 0) continue;
    // The sole rectangle(s) in the step's frame (x along its yaw): [lo, hi] per axis.
    Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
    for (robot::Side side : robot::kSides) {
      const bool right = side == robot::Side::Right;
      if (s.side == plan::Side::Left && right) continue;
      if (s.side == plan::Side::Right && !right) continue;
      const robot::Foot& f = robot.foot(side);
      const Eigen::Vector2d half(f.length / 2, f.width / 2);
      lo = lo.cwiseMin(f.offset - half);
      hi = hi.cwiseMax(f.offset + half);
    }
    lo.array() -= margin;
    hi.array() += margin;
    const Eigen::Vector2d mid = (lo + hi) / 2;
    const Eigen::Vector3d center_xy = plan::yaw_rotation(s.yaw) * Eigen::Vector3d(mid.x(), mid.y(), 0);
    TerrainBox b;
    b.name = "step_" + std::to_string(i);
    b.center = Eigen::Vector3d(s.position.x() + center_xy.x(), s.position.y() + center_xy.y(), z / 2);
    b.half_size = Eigen::Vector3d((hi.x() - lo.x()) / 2, (hi.y() - lo.y()) / 2, z / 2);
    b.yaw = s.yaw;
    boxes.push_back(b);
  }
  return boxes;
}

Wrench ft_wrench(const mjModel*, const mjData* d, const MujocoIndex& x, robot::Side side) {
  const std::size_t i = robot::index(side);
  const Eigen::Matrix3d R = mat3(d->site_xmat + 9 * x.sensor_site[i]);
  Wrench w;
  // MuJoCo: the force of the parent on the sensor body's subtree, site frame; gaitkit: the
  // ground reaction on the foot, world axes (see the header).
  w.force = -(R * vec3(d->sensordata + x.force[i].adr));
  w.torque = -(R * vec3(d->sensordata + x.torque[i].adr));
  return w;
}

Eigen::Vector3d ft_sensor_position(const mjModel*, const mjData* d, const MujocoIndex& x, robot::Side side) {
  return vec3(d->site_xpos + 3 * x.sensor_site[robot::index(side)]);
}

Eigen::Vector3d imu_acceleration(const mjModel* m, const mjData* d, const MujocoIndex& x) {
  const Eigen::Matrix3d R = mat3(d->site_xmat + 9 * x.imu_site);
  return R * vec3(d->sensordata + x.imu_acc.adr) + vec3(m->opt.gravity);
}

Eigen::Quaterniond imu_orientation(const mjModel*, const mjData* d, const MujocoIndex& x) {
  const mjtNum* q = d->sensordata + x.imu_quat.adr;
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
}

Eigen::Vector3d imu_angular_velocity(const mjModel*, const mjData* d, const MujocoIndex& x) {
  return vec3(d->sensordata + x.imu_gyro.adr);
}

FloorContacts floor_contacts(const mjModel* m, const mjData* d, const MujocoIndex& x) {
  FloorContacts out;
  std::array<double, 3> fz_sum{0, 0, 0};  // right, left, total
  auto add = [](ContactPatch& p, double& fz, const Eigen::Vector3d& f, const Eigen::Vector3d& pos) {
    p.force += f;
    p.cop += f.z() * pos;
    fz += f.z();
    ++p.points;
  };
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    const bool world1 = m->geom_bodyid[con.geom1] == 0, world2 = m->geom_bodyid[con.geom2] == 0;
    if (!world1 && !world2) ++out.self_points;
    if (world1 == world2) continue;
    mjtNum f6[6];
    mj_contactForce(m, d, c, f6);
    // Contact frame: rows of con.frame, the normal first, pointing from geom1 to geom2;
    // the force is the one geom1 exerts on geom2.
    const Eigen::Matrix3d frame = mat3(con.frame);
    Eigen::Vector3d f = frame.transpose() * vec3(f6);
    if (world2) f = -f;
    const int robot_geom = world1 ? con.geom2 : con.geom1;
    const Eigen::Vector3d pos = vec3(con.pos);
    add(out.total, fz_sum[2], f, pos);
    bool sole = false;
    for (std::size_t i = 0; i < 2; ++i)
      if (robot_geom == x.sole_geom[i]) add(out.soles[i], fz_sum[i], f, pos), sole = true;
    if (!sole) ++out.other_points;
  }
  for (std::size_t i = 0; i < 2; ++i)
    if (fz_sum[i] != 0) out.soles[i].cop /= fz_sum[i];
  if (fz_sum[2] != 0) out.total.cop /= fz_sum[2];
  return out;
}

}  // namespace gaitkit::sim
