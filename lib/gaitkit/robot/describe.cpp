#include "gaitkit/robot/describe.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <regex>
#include <set>

#include "gaitkit/io/error.h"
#include "gaitkit/robot/kinematics.h"
#include "gaitkit/robot/text.h"

namespace gaitkit::robot {

namespace {

constexpr double kAutoSoleHeightTolerance = 0.005;  // m: boxes this close to the lowest are soles
constexpr double kAutoSoleMinNormalZ = 0.9;          // bottom face at most ~25 deg from horizontal

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Bottom-face height of a box sole candidate in the root frame.
double sole_height(const Eigen::Isometry3d& link_pose, const SoleSpec& s) {
  return (link_pose * s.xyz).z();
}

std::vector<SoleSpec> detect_soles(const Model& m, const std::vector<Eigen::Isometry3d>& T) {
  struct Candidate {
    int link;
    SoleSpec sole;
    double z;
  };
  std::vector<Candidate> cands;
  for (std::size_t l = 0; l < m.links.size(); ++l)
    for (const BoxShape& b : m.links[l].boxes) {
      SoleSpec s = sole_from_box(m.links[l].name, b);
      const Eigen::Vector3d n = (T[l] * pose_from_xyz_rpy(s.xyz, s.rpy)).linear().col(2);
      if (n.z() < kAutoSoleMinNormalZ) continue;
      cands.push_back({static_cast<int>(l), s, sole_height(T[l], s)});
    }
  const std::string hint = "; give --sole, --sole-file or --foot";
  if (cands.empty()) throw InputError(m.source + ": cannot find the soles: no box collision geometry faces down" + hint);
  double zmin = cands[0].z;
  for (const auto& c : cands) zmin = std::min(zmin, c.z);
  std::vector<SoleSpec> out;
  std::vector<const Candidate*> best;  // lowest box per link, in link order
  for (const auto& c : cands) {
    if (c.z > zmin + kAutoSoleHeightTolerance) continue;
    auto it = std::find_if(best.begin(), best.end(), [&](const Candidate* b) { return b->link == c.link; });
    if (it == best.end())
      best.push_back(&c);
    else if (c.z < (*it)->z)
      *it = &c;
  }
  if (best.size() != 2) {
    std::string names;
    for (const auto* b : best) names += (names.empty() ? "" : ", ") + m.links[b->link].name;
    throw InputError(m.source + ": cannot find the soles: " + std::to_string(best.size()) +
                     " link(s) have box collision geometry at the lowest height (" + names + ")" + hint);
  }
  for (const auto* b : best) out.push_back(b->sole);
  return out;
}

// A rigid (fixed-joint-only) descendant of one of the foot links?
bool rigidly_on(const Model& m, int link, const std::array<int, 2>& foot_links) {
  for (int l = link; l >= 0;) {
    if (l == foot_links[0] || l == foot_links[1]) return l != link;
    const int j = m.links[l].parent_joint;
    if (j < 0 || m.joints[j].type != JointType::Fixed) return false;
    l = m.joints[j].parent;
  }
  return false;
}

bool looks_like_ft(const std::string& name) {
  static const std::regex ft_word("(^|[^a-z])fts?([^a-z]|$)");
  const std::string n = lower(name);
  return n.find("sensor") != std::string::npos || n.find("force") != std::string::npos || std::regex_search(n, ft_word);
}

int detect_imu(const Model& m) {
  static const char* kNames[] = {"gsensor", "imu", "imu_link", "imu_frame", "accelerometer"};
  for (const char* want : kNames)
    for (std::size_t l = 0; l < m.links.size(); ++l)
      if (lower(m.links[l].name) == want) return static_cast<int>(l);
  for (std::size_t l = 0; l < m.links.size(); ++l)
    if (lower(m.links[l].name).find("imu") != std::string::npos) return static_cast<int>(l);
  return -1;
}

std::string parent_name(const Model& m, int link) {
  const int j = m.links[link].parent_joint;
  return j < 0 ? std::string() : m.links[m.joints[j].parent].name;
}

int require_link(const Model& m, const std::string& option, const std::string& name) {
  const int l = m.find_link(name);
  if (l < 0) throw InputError(m.source + ": " + option + ": no link named '" + name + "'");
  return l;
}

}  // namespace

std::string base_name(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

Robot describe(const Model& model, const DescribeOptions& o) {
  if (!(o.gravity > 0)) throw InputError("gravity must be positive, got " + format_number(o.gravity));
  const JointValues q = joint_values(model, o.posture);
  const std::vector<Eigen::Isometry3d> T = forward_kinematics(model, q);
  const MassProperties mp = mass_properties(model, T);
  if (!(mp.mass > 0))
    throw InputError(model.source + ": total mass is zero (no link has an <inertial> with a positive <mass>)");

  // --- soles
  std::vector<SoleSpec> soles;
  for (const SoleSpec& s : o.soles) {
    if (model.find_link(s.link) < 0) {
      if (s.file.empty()) throw InputError(model.source + ": --sole: no link named '" + s.link + "'");
      throw InputError(s.file + ": planar_surface '" + s.surface + "': no link named '" + s.link + "' in " +
                       model.source);
    }
    soles.push_back(s);
  }
  for (const std::string& name : o.foot_links) {
    const int l = require_link(model, "--foot", name);
    const auto& boxes = model.links[l].boxes;
    if (boxes.empty()) throw InputError(model.source + ": --foot: link '" + name + "' has no box collision geometry");
    SoleSpec best = sole_from_box(name, boxes[0]);
    for (const BoxShape& b : boxes) {
      SoleSpec s = sole_from_box(name, b);
      if (sole_height(T[l], s) < sole_height(T[l], best)) best = s;
    }
    soles.push_back(best);
  }
  if (soles.empty()) soles = detect_soles(model, T);
  if (soles.size() != 2)
    throw InputError(model.source + ": expected two soles (one per foot), got " + std::to_string(soles.size()) +
                     " from --sole, --sole-file and --foot");
  if (soles[0].link == soles[1].link)
    throw InputError(model.source + ": both soles are on link '" + soles[0].link + "'");

  std::array<int, 2> link{model.find_link(soles[0].link), model.find_link(soles[1].link)};
  std::array<Eigen::Isometry3d, 2> sole_in_link, S;  // S: sole frames relative to the root link
  std::array<Eigen::Vector3d, 2> ankle, F;           // ankle in the sole frame, foot origin (root)
  for (int i = 0; i < 2; ++i) {
    sole_in_link[i] = pose_from_xyz_rpy(soles[i].xyz, soles[i].rpy);
    S[i] = T[link[i]] * sole_in_link[i];
    ankle[i] = sole_in_link[i].inverse().translation();
    F[i] = S[i] * Eigen::Vector3d(ankle[i].x(), ankle[i].y(), 0);
  }

  // --- leveling (see the header): rotate the mean sole normal onto +z, lower sole on z = 0.
  Eigen::Vector3d n = S[0].linear().col(2) + S[1].linear().col(2);
  if (!(n.norm() > 1e-9)) throw InputError(model.source + ": the two soles face opposite ways at this posture");
  n.normalize();
  Eigen::Isometry3d W = Eigen::Isometry3d::Identity();
  W.linear() = Eigen::Quaterniond::FromTwoVectors(n, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double z0 = std::min((W.linear() * S[0].translation()).z(), (W.linear() * S[1].translation()).z());
  const Eigen::Vector3d mid = W.linear() * (F[0] + F[1]) / 2;
  W.translation() = Eigen::Vector3d(-mid.x(), -mid.y(), -z0);

  // --- sides: larger world y is the left foot.
  const double y0 = (W * F[0]).y(), y1 = (W * F[1]).y();
  if (std::abs(y0 - y1) < 1e-6)
    throw InputError(model.source + ": cannot tell the left foot from the right: the soles on '" + soles[0].link +
                     "' and '" + soles[1].link + "' are at the same lateral position");
  std::array<int, 2> of_side{};  // of_side[index(Side)] = sole index
  of_side[index(Side::Left)] = y0 > y1 ? 0 : 1;
  of_side[index(Side::Right)] = 1 - of_side[index(Side::Left)];

  Robot r;
  r.name = model.name;
  r.urdf = base_name(model.source);
  r.gravity = o.gravity;
  r.mass = mp.mass;
  r.com = W * mp.com;
  r.com_height = r.com.z();
  if (!(r.com_height > 0))
    throw InputError(model.source + ": the centre of mass is not above the soles at this posture (height " +
                     format_number(r.com_height) + " m)");
  r.omega = lipm_omega(r.gravity, r.com_height);
  r.step_cycle = o.step_cycle;
  r.posture = o.posture;
  if (r.posture.source != "<posture>") r.posture.source = base_name(r.posture.source);

  Leveling lev;
  const Eigen::AngleAxisd aa(W.linear());
  lev.angle = aa.angle();
  lev.axis = lev.angle == 0 ? Eigen::Vector3d::UnitX() : aa.axis();
  for (Side side : kSides) {
    const int i = of_side[index(side)];
    const SoleSpec& s = soles[i];
    Foot f;
    f.link = s.link;
    f.sole_source = s.source;
    f.sole_xyz = s.xyz;
    f.sole_rpy = s.rpy;
    f.length = s.length;
    f.width = s.width;
    f.center = s.center;
    f.ankle = ankle[i];
    complete_foot(f, false);
    const Eigen::Matrix3d R = W.linear() * S[i].linear();
    f.position = W * F[i];
    f.yaw = std::atan2(R(1, 0), R(0, 0));
    // angle between the sole normal R.col(2) and +z (atan2 keeps tiny angles exact, acos would not)
    lev.sole_tilt[index(side)] = std::atan2(std::hypot(R(0, 2), R(1, 2)), R(2, 2));
    lev.sole_z[index(side)] = (W * S[i].translation()).z();
    r.foot(side) = f;
  }
  r.leveling = lev;

  // --- force/torque sensors
  std::vector<std::string> ft = o.ft_links;
  const std::array<int, 2> foot_links{link[of_side[0]], link[of_side[1]]};
  if (ft.empty())
    for (std::size_t l = 0; l < model.links.size(); ++l)
      if (rigidly_on(model, static_cast<int>(l), foot_links) && looks_like_ft(model.links[l].name))
        ft.push_back(model.links[l].name);
  std::set<std::string> seen;
  for (const std::string& name : ft) {
    const int l = require_link(model, "--ft", name);
    if (!seen.insert(name).second) throw InputError(model.source + ": --ft: '" + name + "' is given twice");
    FtSensor s;
    s.name = name;
    s.parent = parent_name(model, l);
    const Eigen::Vector3d p = T[l].translation();
    s.position = W * p;
    s.height = s.position->z();
    for (Side side : kSides) {
      const int i = of_side[index(side)];
      if (!model.is_ancestor_or_self(link[i], l)) continue;
      s.foot = side;
      s.offset = S[i].inverse() * p - Eigen::Vector3d(ankle[i].x(), ankle[i].y(), 0);
      s.height = s.offset->z();
      break;
    }
    r.ft_sensors.push_back(s);
  }

  // --- IMU
  const int imu = o.imu_link ? require_link(model, "--imu", *o.imu_link) : detect_imu(model);
  if (imu >= 0) r.imu = Imu{model.links[imu].name, parent_name(model, imu), W * T[imu].translation()};
  return r;
}

Eigen::Isometry3d leveled_root_pose(const Model& model, const Robot& robot) {
  const Foot& f = robot.foot(Side::Right);
  if (!robot.leveling || !f.position)
    throw InputError("robot '" + robot.name + "': no leveling or foot position (not a describe() result)");
  const int link = require_link(model, "foot", f.link);
  const std::vector<Eigen::Isometry3d> T = forward_kinematics(model, joint_values(model, robot.posture));
  const Eigen::Vector3d origin = T[link] * f.sole_in_link() * Eigen::Vector3d(f.ankle.x(), f.ankle.y(), 0);
  Eigen::Isometry3d W = Eigen::Isometry3d::Identity();
  W.linear() = Eigen::AngleAxisd(robot.leveling->angle, robot.leveling->axis).toRotationMatrix();
  W.translation() = *f.position - W.linear() * origin;
  return W;
}

}  // namespace gaitkit::robot
