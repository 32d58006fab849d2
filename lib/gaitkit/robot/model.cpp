#include "gaitkit/robot/model.h"

#include <algorithm>
#include <cmath>

#include "gaitkit/io/error.h"

namespace gaitkit::robot {

const char* to_string(JointType t) {
  switch (t) {
    case JointType::Fixed: return "fixed";
    case JointType::Revolute: return "revolute";
    case JointType::Continuous: return "continuous";
    case JointType::Prismatic: return "prismatic";
    case JointType::Floating: return "floating";
    case JointType::Planar: return "planar";
  }
  return "unknown";
}

int Model::find_link(std::string_view name) const {
  for (std::size_t i = 0; i < links.size(); ++i)
    if (links[i].name == name) return static_cast<int>(i);
  return -1;
}

int Model::find_joint(std::string_view name) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

double Model::total_mass() const {
  double m = 0;
  for (const Link& l : links) m += l.mass;
  return m;
}

bool Model::is_ancestor_or_self(int ancestor, int link) const {
  for (int l = link, guard = 0; l >= 0 && guard <= static_cast<int>(links.size()); ++guard) {
    if (l == ancestor) return true;
    const int j = links[l].parent_joint;
    l = j < 0 ? -1 : joints[j].parent;
  }
  return false;
}

void Model::finalize() {
  for (Link& l : links) {
    l.parent_joint = -1;
    l.child_joints.clear();
  }
  for (std::size_t j = 0; j < joints.size(); ++j) {
    Joint& jt = joints[j];
    if (jt.parent < 0 || jt.child < 0 || jt.parent >= static_cast<int>(links.size()) ||
        jt.child >= static_cast<int>(links.size()))
      throw InputError(source + ": joint '" + jt.name + "' does not connect two links");
    if (links[jt.child].parent_joint >= 0)
      throw InputError(source + ": link '" + links[jt.child].name + "' has two parent joints");
    links[jt.child].parent_joint = static_cast<int>(j);
    links[jt.parent].child_joints.push_back(static_cast<int>(j));
  }
  root = -1;
  for (std::size_t i = 0; i < links.size(); ++i) {
    if (links[i].parent_joint >= 0) continue;
    if (root >= 0)
      throw InputError(source + ": two root links: '" + links[root].name + "' and '" + links[i].name + "'");
    root = static_cast<int>(i);
  }
  if (root < 0) throw InputError(source + ": no root link (the joints form a cycle)");
  joint_order.clear();
  std::vector<int> stack{root};
  while (!stack.empty()) {
    const int l = stack.back();
    stack.pop_back();
    for (auto it = links[l].child_joints.rbegin(); it != links[l].child_joints.rend(); ++it) {
      joint_order.push_back(*it);
      stack.push_back(joints[*it].child);
    }
  }
  if (joint_order.size() != joints.size()) throw InputError(source + ": the joints do not form a tree");
}

Eigen::Isometry3d pose_from_xyz_rpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = xyz;
  return t;
}

Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& r) {
  // R = Rz(y) Ry(p) Rx(r): r(2,0) = -sin p, r(2,1) = cos p sin r, r(2,2) = cos p cos r,
  // r(1,0) = sin y cos p, r(0,0) = cos y cos p.
  // (+ 0.0 turns a -0 into 0, for tidy documents.)
  const double sp = std::clamp(-r(2, 0), -1.0, 1.0);
  const double pitch = std::asin(sp) + 0.0;
  if (std::abs(sp) < 1 - 1e-12)
    return {std::atan2(r(2, 1), r(2, 2)) + 0.0, pitch, std::atan2(r(1, 0), r(0, 0)) + 0.0};
  // Gimbal lock: only roll -/+ yaw is defined; put it all in yaw.
  return {0.0, pitch, std::atan2(-r(0, 1), r(1, 1)) + 0.0};
}

}  // namespace gaitkit::robot
