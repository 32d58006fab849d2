#include "gaitkit/robot/kinematics.h"

#include <cmath>

#include "gaitkit/io/json.h"
#include "gaitkit/robot/text.h"

namespace gaitkit::robot {

namespace {

[[noreturn]] void posture_fail(const Posture& p, const std::string& joint, const std::string& message) {
  io::fail(p.source, io::Json::json_pointer("/joints") / joint, message);
}

bool within_limits(const Joint& j, double q) {
  if (!j.lower || !j.upper || !(*j.lower < *j.upper)) return true;  // lower == upper: no usable limits
  const double tol = 1e-9 * std::max(1.0, std::abs(*j.upper - *j.lower));
  return q >= *j.lower - tol && q <= *j.upper + tol;
}

std::string limits_text(const Joint& j) {
  std::string s = "[";  // built with += : GCC 12 warns falsely (-Wrestrict) on "[" + std::string
  s += format_number(*j.lower);
  s += ", ";
  s += format_number(*j.upper);
  s += "]";
  return s;
}

}  // namespace

JointValues joint_values(const Model& model, const Posture& posture) {
  JointValues q(model.joints.size(), 0.0);
  std::vector<bool> given(model.joints.size(), false);
  for (const auto& [name, value] : posture.joints) {
    const int j = model.find_joint(name);
    if (j < 0) posture_fail(posture, name, "no joint named '" + name + "' in " + model.source);
    const Joint& jt = model.joints[j];
    if (!jt.movable())
      posture_fail(posture, name, "joint '" + name + "' is " + to_string(jt.type) + " and takes no value");
    q[j] = value;
    given[j] = true;
  }
  // Mimic joints: q = multiplier * q_master + offset, resolved through chains of mimics.
  for (std::size_t j = 0; j < model.joints.size(); ++j) {
    const Joint& jt = model.joints[j];
    if (!jt.mimic || !jt.movable()) continue;
    double mult = 1, off = 0;
    int k = static_cast<int>(j);
    for (std::size_t guard = 0; model.joints[k].mimic; ++guard) {
      const Mimic& m = *model.joints[k].mimic;
      const int master = model.find_joint(m.joint);
      if (master < 0)
        throw InputError(model.source + ": joint '" + model.joints[k].name + "' mimics unknown joint '" + m.joint + "'");
      if (guard > model.joints.size())
        throw InputError(model.source + ": joint '" + jt.name + "' is part of a mimic cycle");
      off = mult * m.offset + off;
      mult = mult * m.multiplier;
      k = master;
    }
    const double value = mult * q[k] + off;
    if (given[j] && std::abs(value - q[j]) > 1e-9 * std::max(1.0, std::abs(value)))
      posture_fail(posture, jt.name,
                   "joint '" + jt.name + "' mimics '" + model.joints[k].name + "' and must be " + format_number(value) +
                       ", got " + format_number(q[j]));
    q[j] = value;
  }
  for (std::size_t j = 0; j < model.joints.size(); ++j) {
    const Joint& jt = model.joints[j];
    if (!within_limits(jt, q[j])) {
      if (given[j])
        posture_fail(posture, jt.name,
                     format_number(q[j]) + " is outside the limits " + limits_text(jt) + " of joint '" + jt.name + "'");
      // Not given and not a mimic: the default 0 is outside the limits.
      if (!jt.mimic)
        posture_fail(posture, jt.name,
                     "joint '" + jt.name + "' is not given (default 0), which is outside its limits " + limits_text(jt));
      // A mimic joint pushed out of its limits by its master: name the master's value.
      throw InputError(posture.source + ": joint '" + jt.name + "' (mimic of '" + jt.mimic->joint + "') would be at " +
                       format_number(q[j]) + ", outside its limits " + limits_text(jt));
    }
  }
  return q;
}

Eigen::Isometry3d joint_motion(const Joint& joint, double q) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  switch (joint.type) {
    case JointType::Revolute:
    case JointType::Continuous: m.linear() = Eigen::AngleAxisd(q, joint.axis).toRotationMatrix(); break;
    case JointType::Prismatic: m.translation() = q * joint.axis; break;
    default: break;
  }
  return m;
}

std::vector<Eigen::Isometry3d> forward_kinematics(const Model& model, const JointValues& q) {
  std::vector<Eigen::Isometry3d> pose(model.links.size(), Eigen::Isometry3d::Identity());
  for (int j : model.joint_order) {
    const Joint& jt = model.joints[j];
    pose[jt.child] = pose[jt.parent] * jt.origin * joint_motion(jt, q[j]);
  }
  return pose;
}

MassProperties mass_properties(const Model& model, const std::vector<Eigen::Isometry3d>& link_poses) {
  MassProperties mp;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < model.links.size(); ++i) {
    const Link& l = model.links[i];
    if (l.mass == 0) continue;
    mp.mass += l.mass;
    moment += l.mass * (link_poses[i] * l.com);
  }
  if (mp.mass > 0) mp.com = moment / mp.mass;
  return mp;
}

}  // namespace gaitkit::robot
